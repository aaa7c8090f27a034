"""Python packaging for mrtm, read by catkin (catkin_python_setup) and by pip."""
import os

from setuptools import find_packages, setup

HERE = os.path.dirname(os.path.abspath(__file__))
#: Installed beside the package, in PREFIX/share/mrtm (mrtm.paths finds them there), for pip
#: and for catkin's install space alike: configs, ontologies, launch files, LCM types.
SHARED = ("config", "ontologies", "launch_scripts", "lcmtypes")


def _shared_files():
    out = {}
    for top in SHARED:
        for folder, _, files in os.walk(os.path.join(HERE, top)):
            rel = os.path.relpath(folder, HERE)
            out[os.path.join("share", "mrtm", rel)] = [os.path.join(rel, f) for f in sorted(files)]
    return sorted(out.items())

try:
    from catkin_pkg.python_setup import generate_distutils_setup
except ImportError:  # pip without Debian's catkin_pkg: same fields, by hand
    def generate_distutils_setup(**kw):
        return dict(name="mrtm", version="0.1.0", **kw)

setup(**generate_distutils_setup(
    packages=find_packages(os.path.join(HERE, "src")),
    package_data={"mrtm.interface": ["page.html", "page.js", "style.css", "login.html"],
                  # the desk's and the guide's catalogues: .po sources, and the .mo
                  # make setup compiles
                  "mrtm.desk": ["locale/*.pot", "locale/*/LC_MESSAGES/*.po",
                                "locale/*/LC_MESSAGES/*.mo"],
                  "mrtm.tour": ["locale/*.pot", "locale/*/LC_MESSAGES/*.po",
                                "locale/*/LC_MESSAGES/*.mo"]},
    package_dir={"": "src"},
    data_files=_shared_files(),
    python_requires=">=3.11",
    install_requires=["lcm>=1.5", "rdflib>=7", "owlrl>=7", "pyparsing>=3.1", "PyYAML>=6",
                      "cryptography>=38"],
    entry_points={"console_scripts": [
        "mrtm-codegen = mrtm.codegen:main",
        "mrtm-kb = mrtm.kb.cli:main",
        "mrtm-plan = mrtm.planner.cli:main",
        "mrtm-bench = mrtm.benchmarks.run:main",
        "mrtm-lcm = mrtm.lcmbus.lcm_mrtm:main",
        "mrtm-lcm-speech = mrtm.lcmbus.speech_agent:main",
        "mrtm-receptionist = mrtm.desk.receptionist:main",
        "mrtm-team = mrtm.tools.team:main",
        "mrtm-guide-interface = mrtm.interface.server:main",
        "mrtm-keygen = mrtm.tools.keygen:main",
        "mrtm-eval = mrtm.evaluation.cli:main",
    ]},
))
