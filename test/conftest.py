"""Test-wide set-up: loopback-only DDS and a ROS domain of this run's own.

Every process that starts rclpy inherits this environment: discovery stays on
loopback (nothing leaves the machine) and parallel test runs on one machine do
not hear each other.
"""

import os
import random

import pytest

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(random.Random(os.getpid()).randint(10, 99)))


@pytest.fixture
def probe():
    """A ROS node in this test process (own context) that listens and calls services."""
    from helpers.graph import Probe
    probe = Probe()
    yield probe
    probe.close()
