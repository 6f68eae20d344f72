"""Contract: the hand-written stub (__init__.pyi) and py.typed ship in the package, and the
stub declares every public name with the signature's parameters the code has."""

import ast
import inspect
import pathlib

import hydroservo as hs


def test_the_stub_declares_the_public_api():
    folder = pathlib.Path(hs.__file__).parent
    assert (folder / "py.typed").exists()
    tree = ast.parse((folder / "__init__.pyi").read_text())
    declared = {n.name: n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert set(hs.__all__) <= set(declared), set(hs.__all__) - set(declared)
    for name in hs.__all__:
        obj = getattr(hs, name)
        if inspect.isfunction(obj):
            node = declared[name]
            stub = [a.arg for a in node.args.args + node.args.kwonlyargs]
            code = [p for p in inspect.signature(obj).parameters if inspect.signature(obj).parameters[p].kind not in (inspect.Parameter.VAR_KEYWORD,)]
            assert stub == code, (name, stub, code)
