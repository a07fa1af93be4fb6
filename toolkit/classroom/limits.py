"""What one classroom server holds, and for how long (the command line's defaults; room.py keeps them)."""

MAX_STUDENTS = 40  # our choice: sessions one server keeps at once (`classroom --students`; MEMORY_MB each)
MEMORY_MB = 60  # a session's memory in the server, measured by `bench classroom --students 30`: 62 MB each where the
# jobs run in the server (its last pages, state.KEEP_PAGES of a few MB, its view, and the kitchens worlds.KEEP_WORLDS
# keeps), 15 MB where they run on a cluster
IDLE_MINUTES = 30.0  # our choice: a session idle this long is ended and its memory freed (`--idle-minutes`)
JOINS_PER_MINUTE = 30  # our choice: new sessions one address may open a minute (a lab behind one address joins)
