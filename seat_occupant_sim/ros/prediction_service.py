"""``~/predict_comfort``: the node's comfort prediction, answered without holding up the live run.

The prediction runs in a worker process of its own, at a lower priority (``prediction.nice``),
and the node's side only hands it the request and a snapshot of the live model. In the
node's own process, a prediction on a thread held up the ticks: whenever its Python part
(checks, comfort meters, the kernel call's entry and exit) had the GIL, the stepping thread
waited for it. Measured at 500 Hz on the VM with 32-candidate requests back to back: 73-89
overruns in 10 s with a thread and nice 10 (or SCHED_IDLE) for the kernel; the worker's
figures, and the stepping thread's under SCHED_FIFO, are benchmarks/bench_predict.py's. The
worker also keeps numba, its JIT and scipy out of the node: a node that answers predictions
is as lean as one that does not.

The callback is a coroutine: it takes the snapshot under the node's lock (a few tuples),
submits the work and awaits it, so rclpy's executor goes on serving the input
subscription, parameters and ``~/reset`` meanwhile. Requests queue in the worker; beyond
MAX_QUEUED waiting they are refused. A worker that dies (killed, out of memory) fails the
requests it had, and the next request starts a new one; the worker ends with the node, even
a node killed outright. ``status`` gives the counts for the node's /diagnostics.
"""

from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
import multiprocessing
import os
import time

import numpy as np
from rclpy.task import Future

from seat_occupant_msgs.msg import CandidateComfort
from seat_occupant_msgs.srv import PredictComfort
from seat_occupant_sim.prediction import COMFORT_LOCATIONS, predict_comfort, PredictionError
from seat_occupant_sim.prediction.worker_process import worker_setup
from seat_occupant_sim.ros import diagnostics as diag
from seat_occupant_sim.ros.messages import fill_comfort

MAX_QUEUED = 8
STOP_TIMEOUT_S = 3.0


class PredictionService:
    """Serves PredictComfort for ``node``; ``snapshot(from_live)`` is called under the lock and
    returns (ModelParams, IntegrationParams, SimState or None, live weighting)."""

    def __init__(self, node, snapshot, warm_up: bool = False, nice: int = 19) -> None:
        self._node = node
        self._snapshot = snapshot
        self._nice = nice
        self._worker: ProcessPoolExecutor | None = None
        self.worker_starts = 0
        self._queued = 0
        self.requests = self.answered = self.refused = self.failed = 0
        self.last_compute_time_s = 0.0
        self.last_refusal = ''
        self.warm_up_failure = ''
        # With warm_up, start the worker now and have it load the compiled kernel, before
        # the node steps, so that the first request does not pay for it. Without, no
        # worker runs until the node is asked.
        if warm_up:
            self._warm_up(*snapshot(False))
        node.create_service(PredictComfort, '~/predict_comfort', self._on_request)

    def _pool(self) -> ProcessPoolExecutor:
        """The worker, started on first use (spawned: a fork of a process with DDS threads
        is not safe)."""
        if self._worker is None:
            self._worker = ProcessPoolExecutor(
                1, mp_context=multiprocessing.get_context('spawn'), initializer=worker_setup,
                initargs=(os.getpid(), self._nice))
            self.worker_starts += 1
        return self._worker

    def _warm_up(self, params, integration, _start, weighting) -> None:
        try:
            self._pool().submit(predict_comfort, np.zeros((2, 11)), 100.0, params, integration,
                                weighting, None).result()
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
        """predict_comfort in the worker; a Future the executor wakes up for when it is done."""
        future = Future(executor=self._node.executor)
        future.add_done_callback(lambda _: None)  # its scheduling wakes the executor
        pool = self._pool()

        def done(work):
            error = work.exception()
            if isinstance(error, BrokenProcessPool):
                self._discard(pool)
                future.set_exception(RuntimeError(
                    'the prediction worker process ended; the next request starts a new one'))
            elif error is not None:
                future.set_exception(error)
            else:
                future.set_result(work.result())
        try:
            pool.submit(predict_comfort, *args).add_done_callback(done)
        except BrokenProcessPool:
            self._discard(pool)
            raise RuntimeError('the prediction worker process ended; try again') from None
        return future

    def _discard(self, pool) -> None:
        """Forget a broken worker (the next request starts a new one)."""
        if self._worker is pool:
            self._worker = None
        pool.shutdown(wait=False, cancel_futures=True)

    def status(self, diag_status):
        """The 'prediction' DiagnosticStatus: requests, refusals, failures, last compute time."""
        values = diag.key_values([('requests', self.requests), ('answered', self.answered),
                                  ('refused', self.refused), ('failed', self.failed),
                                  ('waiting', self._queued),
                                  ('worker_running', self._worker is not None),
                                  ('worker_starts', self.worker_starts),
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
        """Drop the queued predictions; give a running one STOP_TIMEOUT_S to finish, then end
        the worker: a node must stop even when its worker does not (the pool's own shutdown
        waits for its processes without a limit)."""
        if self._worker is None:
            return
        pool, self._worker = self._worker, None
        processes = list(pool._processes.values())   # noqa: SLF001 - to bound the wait
        pool.shutdown(wait=False, cancel_futures=True)
        deadline = time.monotonic() + STOP_TIMEOUT_S
        for process in processes:
            process.join(max(0.0, deadline - time.monotonic()))
            if process.is_alive():
                self._node.get_logger().warning(
                    f'~/predict_comfort: the worker (pid {process.pid}) did not end within '
                    f'{STOP_TIMEOUT_S:g} s; killed')
                process.kill()
                process.join(1.0)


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
