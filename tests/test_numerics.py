"""The process settings of ``cbmsynth.numerics``: the worker's allocator."""

import subprocess
import sys

import pytest

# glibc's mallinfo2 (2.33+): hblkhd is the memory held in mmapped chunks
CHILD = """
import ctypes, sys
import numpy as np
from cbmsynth.numerics import keep_large_arrays_on_the_heap

class MallInfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd",
                                               "usmblks", "fsmblks", "uordblks", "fordblks",
                                               "keepcost")]

libc = ctypes.CDLL("libc.so.6")
libc.mallinfo2.restype = MallInfo2
tuned = keep_large_arrays_on_the_heap() if sys.argv[1] == "tune" else False
before = libc.mallinfo2().hblkhd
block = np.ones(1 << 18)  # 2 MiB
print(int(tuned), libc.mallinfo2().hblkhd - before)
"""


def _mapped_growth(mode: str) -> tuple[int, int]:
    out = subprocess.run([sys.executable, "-c", CHILD, mode], capture_output=True, text=True,
                         check=True, env={"MALLOC_TRIM_THRESHOLD_": "65536", "PATH": ""})
    tuned, growth = out.stdout.split()
    return int(tuned), int(growth)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's allocator")
def test_a_worker_takes_its_arrays_from_the_heap_whatever_dask_set():
    """In the environment a Dask nanny gives its workers, a 2 MiB array is a fresh mmap (the
    frozen 128 KiB threshold: page faults on every touch, an munmap on every free); once the
    worker has tuned its allocator the same array comes from the heap."""
    tuned, growth = _mapped_growth("plain")
    assert not tuned and growth >= 2 << 20  # the array and its chunk header, in whole pages
    assert _mapped_growth("tune") == (1, 0)
