from setuptools import find_packages, setup

package_name = 'heli_plant'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['numpy', 'scipy', 'numba', 'heli_common', 'heli_traj', 'heli_ros'],
    zip_safe=True,
    maintainer='heli-fc developers',
    maintainer_email='dev@heli-fc.invalid',
    description=open('package.xml').read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    entry_points={'console_scripts': ['plant_node = heli_plant.node:main']},
)
