"""Launch occupant_node with the shipped default parameters (ROS 2 Jazzy with launch_ros).

    ros2 launch seat_occupant_sim occupant.launch.py params_file:=/path/to/params.yaml

The PyPI-only environment of `make setup` has no launch/launch_ros, so this file
is installed but not executed there (see README).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description() -> LaunchDescription:
    """occupant_node with params_file (default: config/occupant.yaml) and use_sim_time."""
    default_params = os.path.join(get_package_share_directory('seat_occupant_sim'),
                                  'config', 'occupant.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='Parameters of occupant_node'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='Follow /clock (e.g. a replayed log)'),
        Node(package='seat_occupant_sim', executable='occupant_node', name='occupant_node',
             output='screen',
             parameters=[LaunchConfiguration('params_file'),
                         {'use_sim_time': LaunchConfiguration('use_sim_time')}]),
    ])
