"""Ships conf/ inside the wheel as fbcl/conf, so a plain `pip install` composes fbcl's configs.

An editable install (`pip install -e .`) reads the checkout's conf/ instead (fbcl.config.loader)."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithConf(build_py):
    def run(self) -> None:
        super().run()
        if not getattr(self, "editable_mode", False):
            shutil.copytree(Path(__file__).parent / "conf", Path(self.build_lib) / "fbcl" / "conf", dirs_exist_ok=True)


setup(cmdclass={"build_py": BuildPyWithConf})
