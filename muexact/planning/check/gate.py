"""The certification gate: a goal candidate ends the search only if fresh samples certify it.

The search's sequential tests run on one fixed world pool, so the search keeps exactly the paths
that pool happens to under-count (see docs/planning.md, "Guarantee"). The gate certifies each goal
candidate with :func:`muexact.planning.check.certify.certify_path` on samples the search never saw
(a fresh stream per try, from the run's seed) and admits it iff the certified upper bound is at most
``p_max``.

Repeated certification is a selection too: a refused candidate is another chance for a bad path
to pass. Try ``t`` (1, 2, ...) is certified at confidence ``1 - delta_t`` with
``delta_t = (1 - c) / (t (t + 1))``; these sum to at most ``1 - c`` over any number of tries, so
by the union bound the probability that *any* admitted path has ``p_coll > p_max`` is at most
``1 - c``, whatever the search does between tries.
"""

from __future__ import annotations

import math
import time
from fractions import Fraction
from typing import TYPE_CHECKING, Any

import numpy as np

from muexact import interrupt
from muexact.errors import ParameterError

if TYPE_CHECKING:
    from muexact.planning.check.certify import CertifiedPCollision
    from muexact.planning.scenes.scene import Scene

__all__ = ["CertificationGate", "try_confidence"]


def try_confidence(confidence: Fraction, t: int) -> float:
    """The confidence of try ``t``: ``1 - (1 - c) / (t (t + 1))``, rounded up to a float.

    >>> try_confidence(Fraction(99, 100), 1), try_confidence(Fraction(99, 100), 2)
    (0.9950000000000001, 0.9983333333333334)
    """
    if t < 1:
        raise ParameterError("try", f"tries count from 1, got {t}")
    exact = 1 - (1 - confidence) / (t * (t + 1))
    f = float(exact)
    return math.nextafter(f, 1.0) if Fraction(f) < exact else f


class CertificationGate:
    """``gate(poses) -> bool``: certify a goal candidate's path with fresh samples, admit or refuse.

    ``scene`` is the scene the guarantee is about (the original one, also for a baseline);
    ``p_max`` the budget (exact); ``confidence`` the overall ``c``; ``seed`` a
    ``numpy.random.SeedSequence`` whose children feed the tries (one per try);
    ``certify_options`` go to ``certify_path`` (``mode``, ``mc_samples``, ...).
    ``tries``, ``seconds`` and ``admitted`` (the certification of the admitted path, or ``None``)
    are read by :func:`muexact.planning.plan`. ``motion`` (default ``None``: the robot's unicycle
    arcs) is how the swept mode joins a candidate's poses
    (:data:`muexact.planning.scenes.motions.MOTIONS`): a planner whose paths do not drive the
    robot's primitives (``muexact.ompl``'s) sets it to the model of the poses it hands back.
    """

    def __init__(self, scene: Scene, p_max: Fraction, confidence: Fraction,
                 seed: np.random.SeedSequence, **certify_options: Any) -> None:
        if not 0 < confidence < 1:
            raise ParameterError("confidence", f"must lie strictly between 0 and 1, got "
                                               f"{confidence}")
        self.scene = scene
        self.p_max = Fraction(p_max)
        self.confidence = Fraction(confidence)
        self._seed = seed
        self._options = certify_options
        self.tries = 0
        self.seconds = 0.0
        self.admitted: CertifiedPCollision | None = None
        #: every try's certification, in order
        self.certifications: list[CertifiedPCollision] = []
        #: the motion model of the candidates' poses (None: certify_path's default, unicycle)
        self.motion: str | None = None

    def __call__(self, poses: Any) -> bool:
        """Certify the path through ``poses`` (try ``tries + 1``); True iff upper <= p_max.

        A Ctrl-C request during the certification (inside a deferred region) refuses: only a
        finished certification can admit, and the admitted one is kept in ``admitted``.
        """
        from muexact.planning.check.certify import certify_path

        t0 = time.perf_counter()
        self.tries += 1
        (child,) = self._seed.spawn(1)
        cert = None
        options = dict(self._options)
        if self.motion is not None:
            options["motion"] = self.motion
        try:
            cert = certify_path(self.scene, np.asarray(poses, dtype=float),
                                confidence=try_confidence(self.confidence, self.tries),
                                rng=np.random.default_rng(child), **options)
        except KeyboardInterrupt:  # a Ctrl-C inside a deferred region: refuse, the search stops
            if not interrupt.requested():
                raise
        finally:
            self.seconds += time.perf_counter() - t0
        if cert is None:
            return False
        self.certifications.append(cert)
        admit = Fraction(cert.upper) <= self.p_max
        if admit:
            self.admitted = cert
        return admit
