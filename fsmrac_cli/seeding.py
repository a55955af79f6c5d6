"""The one seeding helper: SeedSequence -> independent Generator streams.

Every random signal draws from its own child stream, keyed by the user's seed
and a fixed stream identifier, so the gust and the noise are independent even
when given the same seed, and neither depends on the other's draws.
"""

from __future__ import annotations

import numpy as np

#: Fixed stream identifiers; never reuse or renumber (that would change traces).
STREAMS = {"gust": 1, "noise": 2, "turbulence": 3}


def generator(seed: int, stream: str) -> np.random.Generator:
    """Return the Generator of ``stream`` for a user seed.

    Parameters
    ----------
    seed
        Non-negative integer from the scenario (``disturbance.seed``, ``noise.seed``).
    stream
        One of :data:`STREAMS`.
    """
    sequence = np.random.SeedSequence(entropy=int(seed), spawn_key=(STREAMS[stream],))
    return np.random.Generator(np.random.PCG64(sequence))
