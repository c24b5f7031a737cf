"""The package around the extension: its names, its type stubs (held to the
extension name by name and attribute by attribute) and mypy on the examples."""
import ast
import os
import shutil
import subprocess
import sys

import pytest

import kinoatlas as ka
from kinoatlas import _core

STUB = os.path.join(os.path.dirname(ka.__file__), "_core.pyi")
ALIASES = {"Vector", "Matrix"}  # the stub's own type aliases


def public(names):
    return {n for n in names if not n.startswith("_")} | ({"__version__"} & set(names))


def stub_tree():
    with open(STUB, encoding="utf-8") as f:
        return ast.parse(f.read())


def stub_names(body):
    names = set()
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names - ALIASES


def test_the_package_exports_every_name_of_the_extension_and_names_itself():
    assert set(ka.__all__) == public(dir(_core))
    assert ka.__version__ == _core.__version__
    assert ka.Model.__module__ == "kinoatlas" and ka.plan.__module__ == "kinoatlas"
    assert os.path.isfile(os.path.join(os.path.dirname(ka.__file__), "py.typed"))


def test_the_stubs_name_what_the_extension_has():
    tree = stub_tree()
    assert stub_names(tree.body) == public(dir(_core))
    for node in tree.body:
        if not isinstance(node, ast.ClassDef):
            continue
        cls = getattr(_core, node.name)
        if issubclass(cls, Exception):
            continue  # their attributes are set when raised
        have = {n for n in dir(cls) if not n.startswith("_")}
        stubbed = {n for n in stub_names(node.body) if not n.startswith("_")}
        if node.name == "CheckReport":
            have.add("text")  # set by check() on the report it returns
        assert stubbed == have, node.name


def test_the_stubs_keyword_arguments_are_the_extensions():
    # pybind11 writes each function's signature first in its docstring.
    for node in stub_tree().body:
        if isinstance(node, ast.FunctionDef):
            doc = getattr(_core, node.name).__doc__.split("\n")[0]
            for arg in node.args.args + node.args.kwonlyargs:
                assert f"{arg.arg}:" in doc, (node.name, arg.arg, doc)


@pytest.mark.skipif(shutil.which("mypy") is None and subprocess.run(
    [sys.executable, "-c", "import mypy"], capture_output=True).returncode != 0, reason="mypy not installed")
def test_mypy_strict_accepts_the_examples():
    root = os.path.join(os.path.dirname(__file__), "..", "..")
    examples = [os.path.join(root, "examples", f) for f in os.listdir(os.path.join(root, "examples"))
                if f.endswith(".py")]
    env = dict(os.environ, MYPYPATH=os.path.dirname(os.path.dirname(ka.__file__)))
    done = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--cache-dir", os.devnull,
                           *examples], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stdout + done.stderr
