"""duet from Python, as a notebook would use it: read the hhi handshakes, fit the response
model on four pairs of people, answer a recording of the fifth, and plot the generated B
against the true B.

    PYTHONPATH=build/python MPLBACKEND=Agg python3 examples/notebook.py --out handshake.png

Needs the shared data (DUET_DATA, default ../shared/data); without it, exits with status 77.
"""

import argparse
import os
import pathlib
import sys
import warnings

import matplotlib

matplotlib.use(os.environ.get("MPLBACKEND", "Agg"))
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import duet  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--data", default=os.environ.get("DUET_DATA", "../shared/data"))
parser.add_argument("--out", default="notebook.png", help="the PNG to write")
parser.add_argument("--held-out", type=int, default=2, help="hhi pair of people to answer")
args = parser.parse_args()

hhi = pathlib.Path(args.data) / "hhi"
if not (hhi / "annotation.txt").exists():
    print(f"no hhi data under {args.data}: nothing to do", file=sys.stderr)
    sys.exit(77)

# The recordings' timing notes (frame intervals that vary) are duet.DuetWarning: not needed here.
warnings.simplefilter("ignore", duet.DuetWarning)
# Every handshake as (A, B) clips: A the person who starts, 30 fps, gaps filled.
pairs = duet.read_hhi(hhi, "shaking", lenient=True)
train = [p for p in pairs if p["pair"] != args.held_out]
test = next(p for p in pairs if p["pair"] == args.held_out)
print(f"{len(train)} training recordings, answering {test['name']} ({test['a'].frames} frames)")

# The character's response model and its answer to the held-out A (the README's combination
# for shaking: room frame, diagonal covariances, 7 PCA dimensions, the thesis's trellis).
model = duet.DualModel.fit(train, states=12, covariance="diag", dims=7, seed=1)
generated = model.respond(test["a"], decoder="windowed", window=10, trellis="thesis")
truth = test["b"]

# Per frame, the mean distance (mm) over B's points; the mean-pose baseline beside it.
error = np.linalg.norm(generated.positions - truth.positions, axis=2).mean(axis=1)
mean_pose = model.mean_b_pose.reshape(-1, 3)
baseline = np.linalg.norm(mean_pose[None] - truth.positions, axis=2).mean(axis=1)
print(f"mean error {error.mean():.1f} mm (mean pose {baseline.mean():.1f} mm)")

time_s = np.arange(truth.frames) / truth.fps
hand = truth.point_names.index("hand_7")
figure, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
for axis, name in enumerate("xyz"):
    (line,) = top.plot(time_s, truth.positions[:, hand, axis], label=f"true {name}")
    top.plot(time_s, generated.positions[:, hand, axis], "--", color=line.get_color(),
             label=f"generated {name}")
top.set_ylabel("B's hand_7 (mm)")
top.legend(ncol=3, fontsize="small")
top.set_title(f"{test['name']}: B generated from A by a {model.states}-state dual HMM")
bottom.plot(time_s, error, label=f"windowed decoder ({error.mean():.0f} mm)")
bottom.plot(time_s, baseline, label=f"mean pose ({baseline.mean():.0f} mm)")
bottom.set_xlabel("time (s)")
bottom.set_ylabel("error (mm)")
bottom.legend(fontsize="small")
figure.tight_layout()
figure.savefig(args.out, dpi=100)
print(f"wrote {args.out}")
