"""Every public name has a docstring, and the type stub declares exactly the public API."""

import ast
import inspect
import pathlib

import ironbag

STUB = pathlib.Path(ironbag.__file__).with_name("__init__.pyi")


def public_members(cls):
    return {n for n, v in vars(cls).items() if not n.startswith("__") and (not n.startswith("_") or n == "_time_classify")}


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, classes = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            classes[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("__")}
            classes[node.name] |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    return top, classes


def test_everything_public_has_a_docstring():
    assert ironbag.__doc__ and "Errors" in ironbag.__doc__
    for name in ironbag.__all__:
        obj = getattr(ironbag, name)
        if name == "__version__":
            continue
        assert inspect.getdoc(obj), name
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for member in public_members(obj):
                assert inspect.getdoc(getattr(obj, member)), f"{name}.{member}"
    # numpy style: the functions document their parameters and what they return
    for fn in (ironbag.read_cloud, ironbag.train, ironbag.train_folder, ironbag.ndt_map, ironbag.iron_descriptors,
               ironbag.Model.classify, ironbag.Model.classify_many):
        doc = inspect.getdoc(fn)
        assert "Parameters\n----------" in doc and "Returns\n-------" in doc, fn.__name__


def test_the_stub_declares_the_public_api():
    top, classes = stub_names()
    assert set(ironbag.__all__) == top
    for name, members in classes.items():
        cls = getattr(ironbag, name)
        if issubclass(cls, BaseException):
            continue
        assert public_members(cls) == members, name
    assert STUB.with_name("py.typed").is_file()
