"""Random seeds for LIGGGHTS: every template, distribution and insertion needs its own prime above 10000."""

import numpy as np

from ..validation import positive_integer
from ..errors import InputError


def _is_prime(n):
    if n < 2:
        return False
    if n % 2 == 0:
        return n == 2
    k = 3
    while k * k <= n:
        if n % k == 0:
            return False
        k += 2
    return True


def liggghts_seeds(user_seed, count, *, low=10_007, high=10_000_000):
    """``count`` distinct primes in [low, high), derived reproducibly from ``user_seed`` (LIGGGHTS wants prime seeds).

    The same ``user_seed`` always gives the same list; different seeds give different lists.

    Parameters
    ----------
    user_seed : int
        A non-negative whole number (a test's assembly seed).
    count : int
        How many seeds (one per random insertion or fix).
    low, high : int, optional
        The range of the primes.

    Returns
    -------
    list of int

    Raises
    ------
    InputError
        When ``user_seed`` is not a non-negative whole number or ``count`` is not >= 1.

    Examples
    --------
    >>> liggghts_seeds(1, 3)
    [2606587, 9734719, 5857829]
    >>> liggghts_seeds(1, 3) == liggghts_seeds(1, 3) != liggghts_seeds(2, 3)
    True
    """
    count = positive_integer("seed count", count)
    if not isinstance(user_seed, (int, np.integer)) or isinstance(user_seed, bool) or user_seed < 0:
        raise InputError(f"seed must be a non-negative whole number, got {user_seed!r}")
    rng = np.random.default_rng([int(user_seed), 0x0DEC])
    seeds = []
    while len(seeds) < count:
        candidate = int(rng.integers(low, high))
        while not _is_prime(candidate):
            candidate += 1
        if candidate < high and candidate not in seeds:
            seeds.append(candidate)
    return seeds
