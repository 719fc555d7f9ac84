"""Type stubs ship with the package: wbid/_wbid.pyi (nanobind's stubgen, at build time) beside
the compiled module and the py.typed marker, so editors complete and type checkers check wbid
code. The stub must parse and declare every public name of the compiled module, with the
signatures the module reports."""

import ast
import inspect
import pathlib

import wbid
import wbid._wbid as core


def _stub() -> ast.Module:
    path = pathlib.Path(core.__file__).resolve().with_name("_wbid.pyi")  # installed or build tree
    assert path.is_file(), f"no stub beside {core.__file__}"
    return ast.parse(path.read_text())


def test_package_is_typed():
    assert pathlib.Path(wbid.__file__).with_name("py.typed").is_file()


def test_stub_declares_every_public_name_of_the_module():
    tree = _stub()
    declared = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {name for name in vars(core) if not name.startswith("_")}
    assert public - declared == set()


def test_stub_methods_match_the_module():
    classes = {n.name: n for n in _stub().body if isinstance(n, ast.ClassDef)}
    for name, obj in vars(core).items():
        if name.startswith("_") or not inspect.isclass(obj):
            continue
        methods = {n.name for n in classes[name].body if isinstance(n, ast.FunctionDef)}
        for attr, value in vars(obj).items():
            if not attr.startswith("_") and type(value).__name__ in ("nb_method", "property"):
                assert attr in methods, f"{name}.{attr} is not in the stub"
    init = next(n for n in classes["Task"].body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    assert [a.arg for a in init.args.args] == ["self", "name", "dim", "weight", "inequality"]
