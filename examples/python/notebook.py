# A notebook in cells (# %%), the way a control researcher would start: simulate the thesis's
# five-vehicle MORPH formation, look at the numbers, certify the leader's gains, and draw the
# thesis-style figures. Run it as a script (python3 examples/python/notebook.py [OUT_DIR]) or
# paste the cells into Jupyter. From the build tree: PYTHONPATH=build/python.

# %% Simulate S3 (morph-5): every logged signal is a numpy array
import sys

import numpy as np

import shoal
import shoal.plot

run = shoal.simulate("S3")
t = run["t"]
print(run["scenario"], "-", len(t), "rows,", len(run["vehicles"]), "vehicles")

# %% The tracking error of each vehicle on the last straight (after 300 s)
last = t >= 300.0
for v in run["vehicles"]:
    e = run["columns"][v["name"] + "/e"][last]
    print("%-3s (%s) RMS |e| after 300 s: %.3f m" % (v["name"], v["role"], np.sqrt(np.mean(e ** 2))))

# %% The leader's Prop. 4.2 certificate: passed, but conditional on bounds measured from this run
c = shoal.certify("S3", vehicle="v1")
print("Prop. 4.2 for v1:", c["verdict"], "-", c["standing"])
ok, mismatches = shoal.recheck(__import__("json").dumps(c))
print("recheck:", "ok" if ok else mismatches)

# %% Thesis-style figures: Fig. 7.4 and the formation as vehicle outlines (Fig. 7.3's view)
out = sys.argv[1] if len(sys.argv) > 1 else "."
fig = shoal.plot.figure(run)
fig.savefig(out + "/S3-fig-7.4.png", dpi=120)
shoal.plot.formation(run, times=[60, 150, 250]).savefig(out + "/S3-formation.png", dpi=120)
print("wrote", out + "/S3-fig-7.4.png and", out + "/S3-formation.png")
