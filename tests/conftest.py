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


@pytest.fixture(autouse=True, scope="session")
def _one_blas_thread():
    """Small dense kernels everywhere: BLAS threads only contend on a shared 2-core machine (the
    eigensolvers run 10-30x slower with two threads under load), and one thread is what the sweep
    workers use."""
    from cbmsynth.numerics import single_threaded

    with single_threaded():
        yield
