"""package.xml, setup.py and the colcon layout agree with each other."""

import ast
import subprocess
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

REPO = Path(__file__).resolve().parents[1]


def setup_call() -> dict:
    """The keyword arguments of setup() in setup.py, read without running it."""
    tree = ast.parse((REPO / 'setup.py').read_text())
    call = next(node for node in ast.walk(tree)
                if isinstance(node, ast.Call) and getattr(node.func, 'id', '') == 'setup')
    return {kw.arg: kw.value for kw in call.keywords}


def test_root_package_xml_parses_and_is_ament_python():
    package = parse_package(str(REPO / 'package.xml'))
    package.validate()
    assert package.name == 'seat_occupant_sim'
    assert package.package_format == 3
    assert package.get_build_type() == 'ament_python'
    depends = {d.name for d in package.exec_depends + package.build_depends}
    assert {'rclpy', 'seat_occupant_msgs', 'sensor_msgs', 'geometry_msgs', 'std_srvs',
            'diagnostic_msgs', 'python3-numpy', 'python3-scipy', 'python3-numba'} <= depends


def test_msgs_package_xml_is_an_interface_package():
    package = parse_package(str(REPO / 'seat_occupant_msgs' / 'package.xml'))
    package.validate()
    assert package.get_build_type() == 'ament_cmake'
    assert 'rosidl_interface_packages' in {g.name for g in package.member_of_groups}
    cmake = (REPO / 'seat_occupant_msgs' / 'CMakeLists.txt').read_text()
    interfaces = [*(REPO / 'seat_occupant_msgs' / 'msg').glob('*.msg'),
                  *(REPO / 'seat_occupant_msgs' / 'srv').glob('*.srv')]
    assert any(path.suffix == '.srv' for path in interfaces)
    for path in sorted(interfaces):
        assert f'"{path.parent.name}/{path.name}"' in cmake, f'{path.name} is not generated'


def test_setup_py_matches_package_xml():
    package = parse_package(str(REPO / 'package.xml'))
    kwargs = setup_call()
    assert ast.literal_eval(kwargs['version']) == package.version
    assert ast.literal_eval(kwargs['license']) == package.licenses[0]
    assert ast.literal_eval(kwargs['maintainer_email']) == package.maintainers[0].email


def test_setup_cfg_puts_scripts_where_ros2_run_looks():
    text = (REPO / 'setup.cfg').read_text()
    assert 'script_dir=$base/lib/seat_occupant_sim' in text
    assert 'install_scripts=$base/lib/seat_occupant_sim' in text


@pytest.mark.parametrize('executable', ['occupant_node', 'occupant_recorder', 'seat-occupant'])
def test_built_executables_are_where_ros2_run_looks(executable):
    path = REPO / 'install' / 'seat_occupant_sim' / 'lib' / 'seat_occupant_sim' / executable
    assert path.is_file(), f'{path} missing: run make setup'


@pytest.mark.parametrize('folder', ['config', 'config/presets', 'launch'])
def test_data_files_are_installed_into_share(folder):
    source = sorted(p.name for p in (REPO / folder).glob('*.*') if p.is_file())
    installed = REPO / 'install' / 'seat_occupant_sim' / 'share' / 'seat_occupant_sim' / folder
    assert source, f'{folder} is empty'
    assert sorted(p.name for p in installed.glob('*.*')) == source


def test_colcon_finds_both_packages_when_both_paths_are_named():
    listing = subprocess.run(['colcon', 'list', '--paths', '.', 'seat_occupant_msgs'],
                             cwd=REPO, capture_output=True, text=True, check=True).stdout
    names = sorted(line.split()[0] for line in listing.splitlines())
    assert names == ['seat_occupant_msgs', 'seat_occupant_sim']


def test_plain_colcon_list_misses_the_nested_package():
    """Why the README names both paths: colcon does not descend into a package."""
    listing = subprocess.run(['colcon', 'list'], cwd=REPO, capture_output=True, text=True,
                             check=True).stdout
    assert [line.split()[0] for line in listing.splitlines()] == ['seat_occupant_sim']
