"""Learned identification: networks that read a dataset's records and estimate the labels its
spec randomises (extra ``torch``).

>>> est = aaria.learn.fit(ds, ["length", "mass"], episodes=slice(0, 10_000), seed=0)   # doctest: +SKIP
>>> est.predict(ds, episodes=slice(10_000, None))            # (2000, 2): metres, kilograms  # doctest: +SKIP
>>> print(aaria.learn.evaluate(est, ds, slice(10_000, None), by="axis_inertia").table())  # doctest: +SKIP
>>> aaria.learn.save(est, "beam.pt"); aaria.learn.load("beam.pt")                          # doctest: +SKIP

The recipe (docs/learn.md): inputs clipped to a wide robust range, centred at each sample time
and decorrelated across channels (ZCA whitening), targets in logarithms and standardised, AdamW with a warm-up into a cosine
decay bounded by a wall-clock budget, the best validation epoch kept.
"""

from __future__ import annotations

from aaria._optional import require

require("torch", "aaria.learn")

from aaria.learn.estimator import Estimator, SpecMismatchError, check_writable, load, save  # noqa: E402
from aaria.learn.evaluation import Evaluation, evaluate  # noqa: E402
from aaria.learn.fitting import fit  # noqa: E402

__all__ = ["Estimator", "Evaluation", "SpecMismatchError", "check_writable", "evaluate", "fit", "load", "save"]
