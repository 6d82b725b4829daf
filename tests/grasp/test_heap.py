"""grasp.heap: glibc keeps freed blocks in the heap (a speed setting that changes no result)."""
from __future__ import annotations

import platform

import pytest

from grasp.heap import keep_freed_memory


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="a glibc setting")
def test_glibc_takes_the_settings_once_per_process():
    assert keep_freed_memory() is True
    assert keep_freed_memory() is True  # idempotent
