"""The worked example of docs/diagnose.md: a gyro recording with a hidden thermal drift."""

import allanrs as ar

# Two hours of a static gyro axis at 100 Hz: white noise, bias instability, rate random walk, and a
# slow temperature drift of the bias that the first model does not know about.
truth = {"white": 1.7e-4, "flicker": 1e-5, "rrw": 2e-6, "ramp": 3e-7}
x = ar.simulate(truth, fs=100.0, duration=7200.0, seed=11)
res = ar.adev(x, 100.0, taus="log", n_taus=50, axes=["gyro_z"], units=["rad/s"])

model = ar.fit(res, terms=["white", "flicker", "rrw"])  # the usual three terms
cmp = model.compare(res)
print(cmp)

sug = cmp.suggest()
print(sug)

better = model.add(sug.best.term).fit(res)
print(better)
print(better.compare(res))

ar.plot.compare(res, [model, better], path="docs/compare_example.png")
