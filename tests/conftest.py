import pytest

import cbmsynth


@pytest.fixture(scope="session")
def oh58c():
    return cbmsynth.load_config("oh58c")


@pytest.fixture(scope="session")
def model4(oh58c):
    return cbmsynth.build_model(oh58c, n_planets=4)


@pytest.fixture(scope="session")
def model3(oh58c):
    return cbmsynth.build_model(oh58c, n_planets=3)



@pytest.fixture(scope="module")
def one_blas_thread():
    """Small dense kernels (the per-order eigensolvers, the transient oracle): BLAS threads only
    contend on a shared 2-core machine (10-30x slower under load), and one thread is what the sweep
    workers use. Not session-wide: single-threaded LAPACK rounds some poorly conditioned oh58c
    eigenvectors differently (test_modal's Rayleigh-quotient check moves from <1e-6 to 7e-6)."""
    from cbmsynth.numerics import single_threaded

    with single_threaded():
        yield
