"""The local worker processes: forked from a fork server that has imported the job modules
(on Linux), a fresh process per job when asked."""
import os
import sys

import pytest

from rods_common.executors import PRELOAD, local_processes, worker_context


def _worker():
    """(the job modules were imported before this job, parent pid, own pid, a pybullet
    client is connected)."""
    preloaded = all(name in sys.modules for name in PRELOAD)
    import pybullet
    return preloaded, os.getppid(), os.getpid(), pybullet.isConnected(0)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the fork server is used on Linux")
def test_workers_are_forked_from_a_server_with_the_job_modules_and_fresh_when_asked():
    assert worker_context().get_start_method() == "forkserver"
    with local_processes(1, fresh=True) as ex:
        a, b = ex.submit(_worker).result(), ex.submit(_worker).result()
    for preloaded, parent, _, connected in (a, b):
        assert preloaded, "the job modules were imported again in the worker"
        assert parent != os.getpid(), "forked from the caller, not from the fork server"
        assert not connected
    assert a[2] != b[2], "fresh: a new process for every job"
    assert a[1] == b[1], "both forked from the one server"
    with local_processes(1) as ex:
        pids = {ex.submit(_worker).result()[2] for _ in range(3)}
    assert len(pids) == 1, "not fresh: one process serves every job"
