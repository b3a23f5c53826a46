import pytest

from odec.errors import InputError
from odec.liggghts.seeds import _is_prime, liggghts_seeds


def test_seeds_are_distinct_primes_above_10000():
    seeds = liggghts_seeds(1, 12)
    assert len(set(seeds)) == 12
    assert all(s > 10000 and _is_prime(s) for s in seeds)


def test_seeds_reproducible_and_seed_dependent():
    assert liggghts_seeds(7, 5) == liggghts_seeds(7, 5)
    assert liggghts_seeds(7, 5) != liggghts_seeds(8, 5)


@pytest.mark.parametrize("bad", [-1, 1.5, "3", True])
def test_bad_user_seed_refused(bad):
    with pytest.raises(InputError, match="seed"):
        liggghts_seeds(bad, 3)


def test_is_prime_small_cases():
    assert [n for n in range(30) if _is_prime(n)] == [2, 3, 5, 7, 11, 13, 17, 19, 23, 29]
