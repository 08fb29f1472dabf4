"""Set-up of a process that runs predict_comfort for a live node (the node's
``~/predict_comfort`` worker). No ROS import: unpickling the worker's work loads this and
the model, not rclpy."""

import ctypes
import os
import signal

import numpy as np

PR_SET_PDEATHSIG = 1    # linux/prctl.h: a signal for this process when its parent ends


def worker_setup(node_pid: int, nice: int) -> None:
    """In the worker: end with the node, even one killed outright (an orphaned worker would
    hold numba's JIT memory for good: its task queue never closes, the worker holds both ends);
    load the prediction's machine code at the node's priority, then a nice value ``nice``
    higher (the kernel's threads, started from here, inherit it), so on a busy machine the
    node's ticks come first; and no SIGINT: Ctrl-C reaches the whole process group, and the
    node ends the worker itself. The load comes first because it is a start-up cost, not a
    prediction's: at nice 19 beside two busy processes it took over a minute, which the first
    answer and a node's warm-up (its start) waited on."""
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != node_pid:     # the node ended before prctl took effect
        os._exit(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _load_prediction_code()
    try:
        os.nice(nice)
    except OSError:
        pass  # not permitted here: the prediction runs at the node's priority


def _load_prediction_code() -> None:
    """One tiny prediction: imports the kernels and loads numba's cached machine code (every
    model and request runs the same compiled functions). Imported here, not at the top: the
    node imports this module, and numba stays out of the node."""
    from seat_occupant_sim.model import model_from_options
    from seat_occupant_sim.prediction.predict import predict_comfort
    predict_comfort(np.zeros((1, 11)), 100.0, *model_from_options({}))
