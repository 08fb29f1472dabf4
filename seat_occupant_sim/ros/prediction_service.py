"""``~/predict_comfort``: the node's comfort prediction, answered without holding up the live run.

The callback is a coroutine: it takes a snapshot of the live model under the node's lock (a
few tuples), hands the work to a thread of its own and awaits it, so rclpy's executor goes
on serving the input subscription, parameters and ``~/reset`` meanwhile, and the stepping
thread never waits for the lock. That thread runs the Python part (checks, comfort meters)
at the node's priority; the compiled stepping call, which releases the GIL, runs on a
second thread whose priority (and its OpenMP threads') is lower, so on a busy machine the
ticks come first. Not the whole prediction at the lower priority: a thread the scheduler
starves while it holds the GIL holds up the stepping thread with it (on the loaded VM, a
nice-0 thread woke up to 140 ms late beside a nice-10 one calling a nogil kernel in a
loop, 3-12 ms beside none). Requests queue on the first thread; beyond MAX_QUEUED waiting
they are refused. ``status`` gives the counts for the node's /diagnostics.
"""

from concurrent.futures import ThreadPoolExecutor
import os
import threading
import time

import numpy as np
from rclpy.task import Future

from seat_occupant_msgs.msg import CandidateComfort
from seat_occupant_msgs.srv import PredictComfort
from seat_occupant_sim.prediction import COMFORT_LOCATIONS, predict_comfort, PredictionError
from seat_occupant_sim.ros import diagnostics as diag
from seat_occupant_sim.ros.messages import fill_comfort

MAX_QUEUED = 8
#: How much lower the prediction threads' priority is than the node's (Linux nice per thread).
PREDICTION_NICE = 10


class PredictionService:
    """Serves PredictComfort for ``node``; ``snapshot(from_live)`` is called under the lock and
    returns (ModelParams, IntegrationParams, SimState or None, live weighting)."""

    def __init__(self, node, snapshot, warm_up: bool = False) -> None:
        self._node = node
        self._snapshot = snapshot
        self._worker = ThreadPoolExecutor(1, thread_name_prefix='occupant_prediction')
        self._kernel = ThreadPoolExecutor(1, thread_name_prefix='occupant_prediction_kernel',
                                          initializer=_lower_priority)
        self._queued = 0
        self.requests = self.answered = self.refused = self.failed = 0
        self.last_compute_time_s = 0.0
        self.last_refusal = ''
        self.warm_up_failure = ''
        # With warm_up, load the compiled kernel now, before the node steps, rather than in
        # the first request: loading it (Python, with the GIL) beside the stepping thread
        # competes with the ticks. Its kernel call on the lower-priority thread (as every
        # request's), so that the kernel's threads are created from it and inherit its
        # priority. Without, the node never imports numba until asked.
        if warm_up:
            self._warm_up(*snapshot(False))
        node.create_service(PredictComfort, '~/predict_comfort', self._on_request)

    def _warm_up(self, params, integration, _start, weighting) -> None:
        try:
            self._worker.submit(predict_comfort, np.zeros((2, 11)), 100.0, params,
                                integration, weighting, None, self._run_kernel).result()
        except Exception as error:  # noqa: BLE001 - e.g. a model unstable at its dt
            self.warm_up_failure = str(error)
            self._node.get_logger().warning(f'~/predict_comfort: the warm-up prediction failed '
                                            f'({error}); requests will say why')

    async def _on_request(self, request, response):
        received = time.perf_counter()
        self.requests += 1
        stamp_ns = self._node.get_clock().now().nanoseconds
        try:
            seat = _candidates(request)
            if self._queued >= MAX_QUEUED:
                raise PredictionError(f'{self._queued} predictions are waiting; try again')
            params, integration, start, live_weighting = self._snapshot(request.from_live_state)
            weighting = request.weighting or live_weighting
            self._queued += 1
            try:
                prediction = await self._run(seat, request.sample_rate_hz, params, integration,
                                             weighting, start)
            finally:
                self._queued -= 1
            self._fill(response, prediction, stamp_ns)
            self.answered += 1
        except PredictionError as error:
            self.refused += 1
            self._refuse(response, str(error))
        except Exception as error:  # noqa: BLE001 - a request never takes the node down
            self.failed += 1
            self._node.get_logger().error(f'~/predict_comfort failed: {error!r}')
            self._refuse(response, f'prediction failed: {error}')
        response.compute_time_s = self.last_compute_time_s = time.perf_counter() - received
        return response

    def _run(self, *args) -> Future:
        """predict_comfort on the worker; a Future the executor wakes up for when it is done."""
        future = Future(executor=self._node.executor)
        future.add_done_callback(lambda _: None)  # its scheduling wakes the executor

        def work():
            try:
                future.set_result(predict_comfort(*args, run_kernel=self._run_kernel))
            except Exception as error:  # noqa: BLE001 - handed to the awaiting callback
                future.set_exception(error)
        self._worker.submit(work)
        return future

    def _run_kernel(self, kernel, *args):
        """The compiled call on the lower-priority thread; this one waits without the GIL."""
        return self._kernel.submit(kernel, *args).result()

    def status(self, diag_status):
        """The 'prediction' DiagnosticStatus: requests, refusals, failures, last compute time."""
        values = diag.key_values([('requests', self.requests), ('answered', self.answered),
                                  ('refused', self.refused), ('failed', self.failed),
                                  ('waiting', self._queued),
                                  ('last_compute_time_s', self.last_compute_time_s),
                                  ('last_refusal', self.last_refusal)])
        if self.failed or self.warm_up_failure:
            reason = (f'{self.failed} request(s) failed' if self.failed
                      else f'warm-up failed: {self.warm_up_failure}')
            return diag_status('prediction', diag.WARN, reason, values)
        return diag_status('prediction', diag.OK,
                           f'{self.answered} answered, {self.refused} refused', values)

    def _refuse(self, response, reason: str) -> None:
        self.last_refusal = reason
        response.success = False
        response.message = reason
        self._node.get_logger().warning(f'~/predict_comfort refused: {reason}',
                                        throttle_duration_sec=5.0)

    def _fill(self, response, prediction, stamp_ns: int) -> None:
        frame = self._node.settings['frame_id']
        response.success = True
        response.start_time_s = prediction.start_time_s
        response.duration_s = prediction.duration_s
        response.analysis_rate_hz = prediction.analysis_rate_hz
        for candidate in prediction.candidates:
            msg = CandidateComfort()
            msg.peak_ratio = candidate.peak_ratio
            msg.rms_ratio = candidate.rms_ratio
            msg.seat_peak = candidate.seat_peak_m_s2
            msg.seat_rms = candidate.seat_rms_m_s2
            for location in COMFORT_LOCATIONS:
                comfort = getattr(msg, location)
                comfort.header.frame_id = frame
                fill_comfort(comfort, stamp_ns, location, candidate.comfort[location])
            response.candidates.append(msg)
        response.message = (f'{len(prediction.candidates)} candidate(s) of '
                            f'{prediction.duration_s:g} s, {prediction.weighting} at '
                            f'{prediction.analysis_rate_hz:.6g} Hz')

    def shutdown(self) -> None:
        """Let a running prediction finish; drop the queued ones."""
        self._worker.shutdown(wait=True, cancel_futures=True)
        self._kernel.shutdown(wait=True)


def _lower_priority() -> None:
    """Give the calling thread (and the threads it starts) a nice value PREDICTION_NICE higher:
    on a loaded machine the scheduler then lets the stepping thread run before it."""
    thread = threading.get_native_id()
    try:
        os.setpriority(os.PRIO_PROCESS, thread,
                       min(19, os.getpriority(os.PRIO_PROCESS, thread) + PREDICTION_NICE))
    except OSError:
        pass  # not permitted here: the prediction runs at the node's priority


def _candidates(request) -> np.ndarray:
    """(C, N) from the flat request, or PredictionError (none given, ragged)."""
    values = np.array(request.seat_acceleration, dtype=np.float64)
    count = int(request.candidate_count)
    if count == 0 or values.size == 0:
        raise PredictionError('no candidate seat motion given (candidate_count and '
                              'seat_acceleration must be non-empty)')
    if values.size % count:
        raise PredictionError(f'{values.size} samples do not split into {count} candidates '
                              'of equal length')
    return values.reshape(count, -1)
