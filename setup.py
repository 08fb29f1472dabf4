"""ament_python package of the seated-occupant vibration model and its ROS 2 node."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'seat_occupant_sim'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, f'{PACKAGE}.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml') + glob('config/*.json')),
        (f'share/{PACKAGE}/config/presets', glob('config/presets/*.yaml')),
        (f'share/{PACKAGE}/config/seats', glob('config/seats/*.yaml')),
        (f'share/{PACKAGE}/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='seat_occupant_sim maintainers',
    maintainer_email='maintainers@seat-occupant-sim.org',
    description='Muksian & Nash (1974) seated-occupant vibration model as a live ROS 2 node.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'occupant_node = seat_occupant_sim.ros.occupant_node:main',
            'occupant_recorder = seat_occupant_sim.ros.recorder:main',
            'seat-occupant = seat_occupant_sim.cli:run',
        ],
    },
)
