import glob
import os

from setuptools import find_packages, setup

package_name = 'heli_common'

# The shared configuration lives at the repository root (config/); it is installed into
# share/heli_common/config, so that an installed tree (colcon or pip) finds it without
# the checkout. Every node reads its parameters' defaults from there.
here = os.path.dirname(os.path.abspath(__file__))
config_root = os.path.relpath(os.path.join(here, '..', '..', 'config'), here)
config_files = []
for sub in ('', 'vehicles', 'sensors', 'presets', 'scenarios', 'foxglove'):
    files = sorted(glob.glob(os.path.join(config_root, sub, '*.yaml'))
                   + glob.glob(os.path.join(config_root, sub, '*.json')))
    if files:
        config_files.append((os.path.join('share', package_name, 'config', sub).rstrip('/'),
                             files))

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ] + config_files,
    install_requires=['numpy', 'numba', 'PyYAML'],
    zip_safe=True,
    maintainer='heli-fc developers',
    maintainer_email='dev@heli-fc.invalid',
    description=open('package.xml').read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
)
