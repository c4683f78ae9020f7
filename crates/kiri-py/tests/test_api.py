"""The package's surface: docstrings and type hints on every public function and method, and
stubs (_native.pyi) for exactly what the compiled module defines."""

import ast
import inspect
from pathlib import Path

import kiri
from kiri import _native

PUBLIC_FUNCTIONS = [kiri.simulate, kiri.design, kiri.critical, kiri.branches, kiri.study]


def test_every_public_function_has_a_docstring_and_annotations():
    for f in PUBLIC_FUNCTIONS:
        assert f.__doc__ and len(f.__doc__) > 100, f.__name__
        sig = inspect.signature(f)
        assert sig.return_annotation is not inspect.Signature.empty, f.__name__
        for p in sig.parameters.values():
            assert p.annotation is not inspect.Parameter.empty, (f.__name__, p.name)
    for cls in (kiri.Result, kiri.DesignResult):
        assert cls.__doc__
        for name, member in vars(cls).items():
            if callable(member) or isinstance(member, property):
                assert inspect.getdoc(member), (cls.__name__, name)


def test_stubs_cover_the_compiled_module():
    stub = Path(_native.__file__).with_name("_native.pyi")
    tree = ast.parse(stub.read_text())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    compiled = {n for n in dir(_native) if not n.startswith("_")}
    assert stubbed == compiled
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            assert ast.get_docstring(node), node.name


def test_solve_error_is_a_runtime_error():
    assert issubclass(kiri.SolveError, RuntimeError)
    assert kiri.SolveError.__module__ == "kiri"
