"""A test-side ROS node that listens to topics and calls services, spinning on demand."""

import threading
import time
from collections import defaultdict

import rclpy
from rcl_interfaces.msg import Parameter, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter as RclpyParameter
from rclpy.qos import QoSProfile, ReliabilityPolicy

from seat_occupant_sim import contract


class Probe:
    """Collects messages per topic; everything runs in the test process's own context."""

    def __init__(self, name: str = 'test_probe') -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.messages: dict[str, list] = defaultdict(list)

    def listen(self, msg_type, topic: str, depth: int = 1000) -> list:
        """Start collecting ``topic``; returns the (growing) list of messages."""
        def store(msg, topic=topic):
            self.messages[topic].append(msg)
        self.node.create_subscription(
            msg_type, topic, store,
            QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE))
        return self.messages[topic]

    def wait_for(self, predicate, timeout: float, what: str = 'condition') -> None:
        """Spin until ``predicate()`` is true; AssertionError after ``timeout`` s."""
        end = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > end:
                raise AssertionError(f'timed out after {timeout} s waiting for {what}')
            self.executor.spin_once(timeout_sec=0.05)

    def call(self, srv_type, name: str, request, timeout: float = 20.0):
        """Call a service and return its response."""
        client = self.node.create_client(srv_type, name)
        self.wait_for(client.service_is_ready, timeout, f'service {name}')
        future = client.call_async(request)
        self.wait_for(future.done, timeout, f'response of {name}')
        self.node.destroy_client(client)
        return future.result()

    def set_parameters(self, node_name: str, **values):
        """Set parameters of ``node_name`` (dotted names via ``__`` for ``.``); the results."""
        request = SetParameters.Request()
        for name, value in values.items():
            request.parameters.append(Parameter(
                name=name.replace('__', '.'),
                value=to_parameter_value(value)))
        return self.call(SetParameters, f'/{node_name}/set_parameters', request).results

    def close(self) -> None:
        """Shut this context down."""
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def to_parameter_value(value) -> ParameterValue:
    """Any Python value as a ParameterValue (no type coercion: bad types stay bad)."""
    return RclpyParameter('x', value=value).get_parameter_value()


def diagnostic_values(array, name_part: str) -> dict[str, str]:
    """key -> value of the first status in a DiagnosticArray whose name contains name_part."""
    for status in array.status:
        if name_part in status.name:
            return {kv.key: kv.value for kv in status.values} | {'_message': status.message,
                                                                  '_level': status.level}
    raise KeyError(name_part)


# the node's own topics its recorder records (a root-namespace node)
RECORDED_OWN = tuple(contract.in_log(topic) for topic in contract.OUTPUT_TYPES)


def recorder_listens(probe, topics=RECORDED_OWN, recorder: str = 'occupant_node_recorder'
                     ) -> bool:
    """Whether the node's recorder subscribes to each of ``topics`` (the node's rule for its
    first step, recorder_supervisor.ready; under sim time the node can only check it once a
    /clock came, so a player started before would find it late)."""
    return all(any(info.node_name == recorder
                   for info in probe.node.get_subscriptions_info_by_topic(topic))
               for topic in topics)


def newest_values(arrays, name_part: str) -> dict[str, str]:
    """diagnostic_values of the newest DiagnosticArray holding a status named like name_part
    ({} before one came: an array on /diagnostics may hold others' statuses only)."""
    for array in reversed(arrays):
        try:
            return diagnostic_values(array, name_part)
        except KeyError:
            continue
    return {}


def stamp_s(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def assert_published_at(messages, period_s: float) -> None:
    """Messages one per tick of a node's stepping loop at ``period_s``, judged by the node's
    own stamps (the time each output is for), not by when they arrive here:

    - on average never faster than the period, exactly: ticks fall on absolute deadlines one
      period apart and a stall only merges ticks (the stamps keep the clock's span, backlog
      dropped or not);
    - at the period when on time: a tenth of the steps are within a quarter period of it.
      This side needs the machine to keep some ticks on time (at 200 Hz on a loaded 2-core
      VM during a node's start-up the median step was 1.4 periods), and asks no more.
    """
    import numpy as np
    steps = np.diff([stamp_s(m) for m in messages])
    assert steps.size >= 20, f'{steps.size + 1} messages are too few to judge a rate'
    assert steps.mean() >= period_s * (1 - 1 / steps.size), (steps.mean(), period_s)
    on_time = np.abs(steps - period_s) <= 0.25 * period_s
    assert on_time.mean() >= 0.1, (np.percentile(steps, [10, 50, 90]), period_s)


class SpunNode:
    """A node in a context of its own, spun on a background thread (for tests that block)."""

    def __init__(self, name: str) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:  # noqa: BLE001 - the context is shutting down
                return

    def close(self) -> None:
        """Destroy the node, shut the context down, join the thread."""
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.thread.join(5)
