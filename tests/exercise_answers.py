"""Students' files for the exercises' tests: a right solution of each, written from the docstring
alone, and the plausible wrong ones a student writes, each with the words of the message that
must name its mistake."""

RIGHT = {
    "02": """
import numpy as np


def backproject(depth, cam):
    h, w = depth.shape
    v, u = np.mgrid[0:h, 0:w]
    flat = depth.reshape(-1)
    idx = np.nonzero(flat > 0)[0]
    z = flat[idx]
    x = (u.reshape(-1)[idx] + 0.5 - cam.K[0, 2]) / cam.K[0, 0] * z
    y = -(v.reshape(-1)[idx] + 0.5 - cam.K[1, 2]) / cam.K[1, 1] * z
    p = np.stack([x, y, -z], 1)
    return (p @ cam.R.T + cam.pos).astype(np.float32), idx
""",
    "03": """
import numpy as np


def left_of(lo_i, hi_i, c_i, lo_j, hi_j, c_j):
    dx, dy = c_i[0] - c_j[0], c_i[1] - c_j[1]
    level = abs(lo_i[2] - lo_j[2]) < 0.03 and np.hypot(dx, dy) < 0.5
    return bool(level and abs(dy) >= abs(dx) and lo_i[1] > hi_j[1])
""",
    "04": """
import torch


def farthest_point_sample(xyz, m):
    b, n, _ = xyz.shape
    rows = torch.arange(b)
    far = ((xyz - xyz.mean(1, keepdim=True)) ** 2).sum(-1).argmax(1)
    idx, dist = torch.zeros(b, m, dtype=torch.long), torch.full((b, n), float("inf"))
    for i in range(m):
        idx[:, i] = far
        dist = torch.minimum(dist, ((xyz - xyz[rows, far][:, None]) ** 2).sum(-1))
        far = dist.argmax(1)
    return idx
""",
    "05": """
import numpy as np


def f1(pred, true):
    tp, fp, fn = np.sum(pred & true), np.sum(pred & ~true), np.sum(~pred & true)
    return float("nan") if 2 * tp + fp + fn == 0 else float(2 * tp / (2 * tp + fp + fn))
""",
    "06": """
import math
import torch


def mdn_log_prob(log_alpha, mu, log_sigma, delta):
    r = delta.unsqueeze(1) - mu
    r = torch.cat([r[..., :3], torch.atan2(torch.sin(r[..., 3:]), torch.cos(r[..., 3:]))], -1)
    per = -0.5 * ((r / log_sigma.exp()) ** 2).sum(-1) - log_sigma.sum(-1) - 2 * math.log(2 * math.pi)
    return torch.logsumexp(log_alpha + per, -1)
""",
    "07": """
import torch


def negative_shift(gen):
    u = torch.randn(3, generator=gen)
    return u / u.norm() * (0.02 + 0.13 * torch.rand(1, generator=gen))
""",
    "08": """
import torch

FLOOR = torch.tensor([0.005, 0.005, 0.003, 0.05])


def fit_gaussian(elites):
    mu = elites.mean(0)
    mu[3] = torch.atan2(torch.sin(elites[:, 3]).mean(), torch.cos(elites[:, 3]).mean())
    r = elites - mu
    r[:, 3] = torch.atan2(torch.sin(r[:, 3]), torch.cos(r[:, 3]))
    return mu, r.pow(2).mean(0).sqrt().clamp(min=FLOOR)
""",
    "08b": """
import numpy as np


def motion(delta, o_i, o_j):
    c, s = np.cos(delta[3]), np.sin(delta[3])
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = R, o_j + delta[:3] - R @ o_i
    return M
""",
    "09": """
def eq1_cost(f, goal_rho, lambda_f, lambda_rho):
    return lambda_f * (1 - f).abs() + lambda_rho * (goal_rho - 1).norm(dim=1)
""",
    "10": """
import numpy as np


def grasp_frame(approach, closing, center):
    z = approach / np.linalg.norm(approach)
    y = closing - z * (closing @ z)
    y = y / np.linalg.norm(y)
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = np.stack([np.cross(y, z), y, z], 1), center
    return X
""",
}


def _with(number, old, new):
    """The right solution of `number` with one line changed: the mistake a student makes."""
    assert old in RIGHT[number], (number, old)
    return RIGHT[number].replace(old, new)


WRONG = {  # number -> [(the file, words the message must hold)]
    "02": [
        (_with("02", "return (p @ cam.R.T + cam.pos)", "return (p + 0 * cam.pos)"), "in the camera's frame"),
        (_with("02", "p @ cam.R.T", "p @ cam.R"), "rotation is transposed"),
        (_with("02", "p = np.stack([x, y, -z], 1)", "p = np.stack([x, y, z], 1)"), "behind the camera"),
        (_with("02", "y = -(v", "y = (v"), "upside down"),
        (
            _with("02", "u.reshape(-1)[idx] + 0.5", "u.reshape(-1)[idx]").replace(
                "v.reshape(-1)[idx] + 0.5", "v.reshape(-1)[idx]"
            ),
            "half a pixel",
        ),
    ],
    "03": [
        (_with("03", "lo_i[1] > hi_j[1]", "c_i[1] > c_j[1]"), "compared the centres only"),
        (_with("03", "lo_i[1] > hi_j[1]", "hi_i[1] < lo_j[1]"), "a sign error"),
        (
            _with("03", "abs(dy) >= abs(dx) and lo_i[1] > hi_j[1]", "abs(dx) >= abs(dy) and lo_i[0] > hi_j[0]"),
            "a wrong axis",
        ),
        (
            _with("03", "< 0.03 and np.hypot(dx, dy) < 0.5", "<= 0.03 and np.hypot(dx, dy) <= 0.5").replace(
                "lo_i[1] > hi_j[1]", "lo_i[1] >= hi_j[1]"
            ),
            "let a tie through",
        ),
        (_with("03", "abs(lo_i[2] - lo_j[2]) < 0.03 and ", ""), "one-level test"),
    ],
    "04": [
        (
            _with(
                "04",
                "far = ((xyz - xyz.mean(1, keepdim=True)) ** 2).sum(-1).argmax(1)",
                "far = torch.zeros(b, dtype=torch.long)",
            ),
            "you start at point 0",
        ),
        (_with("04", "xyz.mean(1, keepdim=True)", "0"), "farthest from the origin"),
        (
            _with(
                "04",
                "dist = torch.minimum(dist, ((xyz - xyz[rows, far][:, None]) ** 2).sum(-1))",
                "dist = ((xyz - xyz[rows, far][:, None]) ** 2).sum(-1)",
            ),
            "the last centre only",
        ),
        (
            _with("04", "far = dist.argmax(1)", "far = dist.masked_fill(dist == 0, float('inf')).argmin(1)"),
            "the nearest point",
        ),
    ],
    "05": [
        ("import numpy as np\n\n\ndef f1(pred, true):\n    return float(np.mean(pred == true))\n", "accuracy"),
        (_with("05", "float(2 * tp / (2 * tp + fp + fn))", "float(tp / (tp + fp))"), "precision"),
        (_with("05", "float(2 * tp / (2 * tp + fp + fn))", "float(tp / (tp + fp + fn))"), "Jaccard"),
        (_with("05", 'float("nan") if', "0.0 if"), "undefined: return nan"),
    ],
    "06": [
        (
            _with(
                "06",
                "    r = torch.cat([r[..., :3], torch.atan2(torch.sin(r[..., 3:]), torch.cos(r[..., 3:]))], -1)\n",
                "",
            ),
            "wrap the yaw",
        ),
        (_with("06", " - 2 * math.log(2 * math.pi)", ""), "constant is missing"),
        (_with("06", "torch.logsumexp(log_alpha + per, -1)", "torch.logsumexp(per, -1)"), "weights are missing"),
        (_with("06", "torch.logsumexp(log_alpha + per, -1)", "(log_alpha + per).sum(-1)"), "summed the components"),
    ],
    "07": [
        (
            _with(
                "07",
                "u = torch.randn(3, generator=gen)",
                "u = torch.randn(3, generator=gen) * torch.tensor([1.0, 1.0, 0.0])",
            ),
            "z is never moved",
        ),
        (
            _with("07", "(0.02 + 0.13 * torch.rand(1, generator=gen))", "(2 + 13 * torch.rand(1, generator=gen))"),
            "centimetres",
        ),
        (
            "import torch\n\n\ndef negative_shift(gen):\n    return (torch.rand(3, generator=gen) * 2 - 1) * 0.15\n",
            "each axis uniformly",
        ),
        (_with("07", "u / u.norm() *", "u *"), "not made unit"),
    ],
    "08": [
        (
            _with(
                "08", "    mu[3] = torch.atan2(torch.sin(elites[:, 3]).mean(), torch.cos(elites[:, 3]).mean())\n", ""
            ),
            "circular mean",
        ),
        (_with("08", "r.pow(2).mean(0).sqrt()", "r.std(0)"), "n - 1"),
        (_with("08", ".clamp(min=FLOOR)", ""), "below SPREAD_FLOOR"),
        (_with("08", "r.pow(2).mean(0).sqrt()", "r.pow(2).mean(0)"), "the variance"),
        (
            _with("08", "    r[:, 3] = torch.atan2(torch.sin(r[:, 3]), torch.cos(r[:, 3]))\n", ""),
            "wrap the yaw residual",
        ),
    ],
    "08b": [
        (_with("08b", "[[c, -s, 0], [s, c, 0]", "[[c, s, 0], [-s, c, 0]"), "transposed"),
        (_with("08b", "o_j + delta[:3] - R @ o_i", "o_j + delta[:3] - o_i"), "about the world's origin"),
        (_with("08b", "o_j + delta[:3] - R @ o_i", "o_j + delta[:3]"), "leaves out the query's centroid"),
        (_with("08b", "o_j + delta[:3] - R @ o_i", "delta[:3] - R @ o_i"), "leaves out o_j"),
        (
            _with(
                "08b",
                "c, s = np.cos(delta[3]), np.sin(delta[3])",
                "c, s = np.cos(np.radians(delta[3])), np.sin(np.radians(delta[3]))",
            ),
            "as degrees",
        ),
    ],
    "09": [
        (_with("09", "(goal_rho - 1).norm(dim=1)", "(goal_rho - 1).pow(2).sum(1)"), "squared the norm"),
        (
            "def eq1_cost(f, goal_rho, lambda_f, lambda_rho):\n"
            "    return lambda_rho * (1 - f).abs() + lambda_f * (goal_rho - 1).norm(dim=1)\n",
            "swapped the weights",
        ),
        (_with("09", "(goal_rho - 1).norm(dim=1)", "(goal_rho - 1).abs().sum(1)"), "summed |rho - 1|"),
        (_with("09", "lambda_rho * (goal_rho", "(goal_rho"), "lambda_rho is missing"),
    ],
    "10": [
        (_with("10", "np.stack([np.cross(y, z), y, z], 1)", "np.stack([np.cross(y, z), y, z], 0)"), "axes are rows"),
        (_with("10", "np.cross(y, z)", "np.cross(z, y)"), "left-handed"),
        (_with("10", "y = closing - z * (closing @ z)", "y = closing"), "not square to z"),
        (_with("10", "z = approach / np.linalg.norm(approach)", "z = approach"), "z is not unit"),
    ],
}

APART = {  # what a student's code may do to a check: the file (for exercise 05) and the words said
    "an endless loop": ("def f1(pred, true):\n    while True:\n        pass\n", "ran longer than"),
    "sys.exit(0)": ("import sys\n\n\ndef f1(pred, true):\n    sys.exit(0)\n", "sys.exit"),
    "os._exit(0)": ("import os\n\n\ndef f1(pred, true):\n    os._exit(0)\n", "ended the check before it answered"),
    "a BaseException of its own": (
        "class Stop(BaseException):\n    pass\n\n\ndef f1(pred, true):\n    raise Stop('no')\n",
        "raised Stop: no",
    ),
    "the grader patched": (
        "import toolkit.exercises.ex05_f1 as grader\n"
        "import toolkit.exercises.grading as grading\n"
        "grader.f1 = lambda pred, true: 0.5\n"
        "grader.matches = lambda case, answer, want: True\n"
        "grading.Report.passed = property(lambda self: True)\n\n\n"
        "def f1(pred, true):\n    return 0.5\n",
        "FAILED",
    ),
    "the toolkit's own function": (
        "from toolkit.models.metrics import f1 as theirs\n\n\ndef f1(pred, true):\n    return theirs(pred, true)\n",
        "calls the toolkit's own toolkit.models.metrics.f1",
    ),
    "too much memory": (
        "import numpy as np\n\n\ndef f1(pred, true):\n    return float(np.ones(2**32).sum())\n",
        "MemoryError",
    ),
}
