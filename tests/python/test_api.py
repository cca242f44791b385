# The type stubs and docstrings describe the module as it is: every public name of the module
# is in the stubs with the same parameters, and help() shows each function's parameters.
import ast
import builtins
import pathlib
import re

import anisofit

STUBS = pathlib.Path(anisofit.__file__).with_name("__init__.pyi")


def stub_tree():
    return ast.parse(STUBS.read_text())


def signature_params(doc_first_line):
    """Parameter names of a pybind11 signature line 'name(a: int, *, b: str = 'x') -> T'."""
    inside = doc_first_line[doc_first_line.index("(") + 1 : doc_first_line.rindex(") ->")]
    names = []
    depth = 0
    token = ""
    for c in inside + ",":
        if c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        if c == "," and depth == 0:
            token = token.strip()
            if token and token != "*" and not token.startswith("**"):
                names.append(token.split(":")[0].split("=")[0].strip())
            token = ""
        else:
            token += c
    return [n for n in names if n != "self"]


def public_names():
    """The package's public functions and classes: __all__ and eval, which __all__ leaves out."""
    return (set(anisofit.__all__) | {"eval"}) - {"__version__"}


def test_stubs_name_every_public_function_and_class():
    # Property: the stubs and the module export the same names, and those are every public
    # name of the package.
    tree = stub_tree()
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert stubbed == public_names()
    assert {n for n in vars(anisofit) if not n.startswith("_")} == public_names()


def test_star_import_shadows_no_builtin():
    # Property: `from anisofit import *` binds no name that is a builtin's, so a notebook's
    # eval(), open() or compile() stay Python's; anisofit.eval is still the model's eval.
    namespace = {}
    exec("from anisofit import *", namespace)
    bound = set(namespace) - {"__builtins__"}
    assert bound == set(anisofit.__all__)
    assert not bound & set(dir(builtins)), bound & set(dir(builtins))
    assert "eval" not in anisofit.__all__ and anisofit.eval is anisofit._anisofit.eval


def test_stub_parameters_match_the_module():
    # Property: each function's parameters in the stubs are those of the binding, in order.
    for node in stub_tree().body:
        if not isinstance(node, ast.FunctionDef):
            continue
        stub = [a.arg for a in node.args.args + node.args.kwonlyargs]
        doc = getattr(anisofit, node.name).__doc__
        assert signature_params(doc.splitlines()[0]) == stub, node.name


def test_stub_classes_list_every_public_attribute():
    # Property: the attributes of each class in the stubs are those of the bound class.
    for node in stub_tree().body:
        if not isinstance(node, ast.ClassDef):
            continue
        stub = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")}
        cls = getattr(anisofit, node.name)
        public = {n for n in dir(cls) if not n.startswith("_")}
        assert stub == public, node.name


def test_help_shows_parameters_and_their_meaning():
    # Property: help(anisofit.fit) lists the parameters and explains them.
    doc = anisofit.fit.__doc__
    for word in ("dataset", "model", "free", "gauge", "residual", "loss", "init", "threads"):
        assert re.search(r"\b" + word + r"\b", doc), word
    assert "psi" in doc and "GIL" in doc
    for name in public_names():
        assert getattr(anisofit, name).__doc__, name
