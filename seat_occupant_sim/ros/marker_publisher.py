"""occupant/markers: the shared marker geometry (visual.marker_geometry) as visualization_msgs.

Built only while someone subscribes, so an unwatched node pays one subscription count a period.
"""

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point
from visualization_msgs.msg import Marker, MarkerArray

from seat_occupant_sim import contract
from seat_occupant_sim.ros.messages import set_stamp
from seat_occupant_sim.visual.marker_geometry import OccupantMarkers, lifetime_s


class MarkerOutput:
    """Publisher and geometry of the node's markers."""

    def __init__(self, node, params, settings: dict) -> None:
        self.publisher = node.create_publisher(MarkerArray, contract.MARKERS_TOPIC, 10)
        self.frame_id = settings['frame_id']
        self.configure(params, settings)

    def configure(self, params, settings: dict) -> None:
        """(Re)read the model's joins and the marker settings."""
        self.geometry = OccupantMarkers(params, settings['markers.scale'],
                                        settings['markers.motion'])
        life = lifetime_s(settings['markers.rate_hz'])
        self.lifetime = Duration(sec=int(life), nanosec=round((life % 1.0) * 1e9))

    def heard(self) -> bool:
        """Whether anyone listens to the markers."""
        return self.publisher.get_subscription_count() > 0

    def publish(self, stamp_ns: int, relative_displacement, seat_displacement: float,
                peak_ratio, seat_travel) -> None:
        """Build and publish the markers of one state, if anyone listens."""
        if not self.heard():
            return
        array = MarkerArray()
        for spec in self.geometry.build(relative_displacement, seat_displacement, peak_ratio,
                                        seat_travel):
            marker = Marker(ns=spec.ns, id=spec.id, type=spec.type, action=Marker.ADD,
                            lifetime=self.lifetime, text=spec.text)
            marker.header.frame_id = self.frame_id
            set_stamp(marker.header.stamp, stamp_ns)
            marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = \
                spec.position
            marker.pose.orientation.w = 1.0
            marker.scale.x, marker.scale.y, marker.scale.z = spec.scale
            marker.color.r, marker.color.g, marker.color.b, marker.color.a = spec.rgba
            marker.points = [Point(x=x, y=y, z=z) for x, y, z in spec.points]
            array.markers.append(marker)
        self.publisher.publish(array)
