import glob

from setuptools import find_packages, setup

package_name = 'heli_bringup'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', sorted(glob.glob('launch/*.launch.xml'))),
    ],
    install_requires=[
        'numpy', 'PyYAML', 'mcap', 'rosbags', 'foxglove-sdk', 'websockets', 'heli_common',
        'heli_ros', 'heli_plant', 'heli_traj', 'heli_slow_ctrl', 'heli_fast_ctrl', 'heli_nav',
        'heli_view', 'heli_analysis'],
    zip_safe=True,
    maintainer='heli-fc developers',
    maintainer_email='dev@heli-fc.invalid',
    description=open('package.xml').read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    entry_points={'console_scripts': ['heli = heli_bringup.cli:main']},
)
