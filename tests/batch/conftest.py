"""Fixtures of the batch tests: a folder of inputs with bad ones, and a real LocalCluster."""

import faulthandler
import logging

import pytest

from batch_inputs import make_folder

#: Seconds after which a hung cluster test ends the session with a traceback (never a hang).
CLUSTER_TIMEOUT = 120


@pytest.fixture
def folder(tmp_path):
    return make_folder(tmp_path)


@pytest.fixture(scope="module")
def cluster():
    """A real LocalCluster of two worker processes (one thread each), for the module."""
    distributed = pytest.importorskip("distributed")
    faulthandler.dump_traceback_later(CLUSTER_TIMEOUT, exit=True)
    client = distributed.Client(n_workers=2, threads_per_worker=1, processes=True,
                                dashboard_address=":0", silence_logs=logging.ERROR)
    try:
        client.wait_for_workers(2, timeout=60)
        yield client
    finally:
        client.close()
        faulthandler.cancel_dump_traceback_later()
