"""Python packaging for mrtm, read by catkin (catkin_python_setup) and by pip."""
import os

from setuptools import find_packages, setup

HERE = os.path.dirname(os.path.abspath(__file__))

try:
    from catkin_pkg.python_setup import generate_distutils_setup
except ImportError:  # pip without Debian's catkin_pkg: same fields, by hand
    def generate_distutils_setup(**kw):
        return dict(name="mrtm", version="0.1.0", **kw)

setup(**generate_distutils_setup(
    packages=find_packages(os.path.join(HERE, "src")),
    package_data={"mrtm.interface": ["page.html", "page.js", "style.css", "login.html"]},
    package_dir={"": "src"},
    python_requires=">=3.11",
    install_requires=["lcm>=1.5", "rdflib>=7", "owlrl>=7", "pyparsing>=3.1", "PyYAML>=6"],
    entry_points={"console_scripts": [
        "mrtm-codegen = mrtm.codegen:main",
        "mrtm-kb = mrtm.kb.cli:main",
        "mrtm-plan = mrtm.planner.cli:main",
        "mrtm-bench = mrtm.bench:main",
        "mrtm-lcm = mrtm.lcmbus.lcm_mrtm:main",
        "mrtm-lcm-speech = mrtm.lcmbus.speech_agent:main",
        "mrtm-receptionist = mrtm.desk.receptionist:main",
        "mrtm-team = mrtm.tools.team:main",
        "mrtm-guide-interface = mrtm.interface.server:main",
        "mrtm-keygen = mrtm.tools.keygen:main",
        "mrtm-eval = mrtm.evaluation.cli:main",
    ]},
))
