"""The run's sizes: one profile chosen at the entry point; quick() is smaller everywhere it differs."""

import dataclasses

from toolkit import sizes


def test_the_environment_chooses_the_profile_and_nothing_else_does():
    assert sizes.chosen({}) == sizes.full() == sizes.FULL
    assert sizes.chosen({"TOOLKIT_QUICK": "0"}).name == "full"
    assert sizes.chosen({"TOOLKIT_QUICK": "1"}) == sizes.quick()


def test_quick_sizes_are_no_larger_than_full_ones():
    full, quick = sizes.full(), sizes.quick()
    for f in dataclasses.fields(sizes.Sizes):
        a, b = getattr(full, f.name), getattr(quick, f.name)
        if f.name == "name" or a == b:
            continue
        if isinstance(a, tuple) and len(a) == len(b):  # a range: each end no larger
            assert all(0 < y <= x for x, y in zip(a, b)), f.name
        elif isinstance(a, tuple):  # a choice of values: some of them
            assert set(b) <= set(a), f.name
        elif a is None:  # full: all of them
            assert b is not None and b > 0, f.name
        else:
            assert b is None or 0 < b < a, f.name
