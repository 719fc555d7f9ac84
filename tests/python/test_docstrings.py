"""Every public part of the Python API has a docstring: each public class of the compiled module
wbid._wbid (enums included; their values need none), each module-level function, each method
(__init__ included, every overload; other dunders and private names excluded) and each property,
and the same for the pure-Python classes and functions that wbid/__init__.py re-exports.

How nanobind shows a docstring: a function's __doc__ is its signature line(s), then a blank line
and the docstring when one was given (per overload: "Overloaded function." and numbered entries
when the overloads' docstrings differ); its __nb_signature__ holds (signature, docstring or None,
defaults) per overload. A property is a plain `property` whose getter is a nanobind function; with
no docstring its __doc__ is just the getter's signature, "(self) -> type".

The compiled module's docstrings are also checked to be plain text: MkDocs/mkdocstrings render them
as Markdown, where an asterisk, a backquote, a pair of word-boundary underscores or an HTML tag is
markup."""

import inspect
import re
import types

import wbid
import wbid._wbid as core

_NB_FUNCTION_TYPES = ("nb_func", "nb_method", "nb_bound_method")


def _is_nb_function(obj) -> bool:
    return type(obj).__name__ in _NB_FUNCTION_TYPES


def _overload_docs(func) -> list:
    """The docstring of each overload of a nanobind function (None: none given)."""
    signatures = getattr(func, "__nb_signature__", None)
    if signatures is not None:
        return [entry[1] for entry in signatures]
    # Without __nb_signature__: parse __doc__ (signature lines, blank line, docstring(s)).
    doc = func.__doc__ or ""
    head, _, body = doc.partition("\n\n")
    count = len([line for line in head.splitlines() if line.strip()]) or 1
    if not body.strip():
        return [None] * count
    if not body.startswith("Overloaded function."):
        return [body] * count
    entries = re.split(r"^\d+\. ``.*``$", body, flags=re.M)[1:]
    return [entry.strip() or None for entry in entries] or [None] * count


def _missing_overloads(func) -> list:
    """1-based indices of the overloads without a docstring."""
    return [i + 1 for i, doc in enumerate(_overload_docs(func)) if not (doc and doc.strip())]


def _has_doc(obj) -> bool:
    return bool(obj.__doc__ and obj.__doc__.strip())


def _function_offenders(label: str, func) -> list:
    if _is_nb_function(func):
        missing = _missing_overloads(func)
        count = len(_overload_docs(func))
        if count > 1:
            return [f"{label} (overload {i} of {count})" for i in missing]
        return [label] if missing else []
    return [] if _has_doc(func) else [label]


def _property_offenders(label: str, prop: property) -> list:
    if _is_nb_function(prop.fget):
        return _function_offenders(label, prop.fget)
    doc = (prop.__doc__ or "").strip()
    return [] if doc and not re.fullmatch(r"\(self\)\s*->.*", doc) else [label]


def _public_member(name: str) -> bool:
    return name == "__init__" or not name.startswith("_")


def _class_offenders(cls) -> list:
    """The class itself (no class docstring) and its own undocumented members, as Class.member."""
    offenders = [] if _has_doc(cls) else [cls.__name__]
    class_doc = cls.__doc__ or ""
    for name, value in vars(cls).items():
        if not _public_member(name):
            continue
        label = f"{cls.__name__}.{name}"
        if isinstance(value, property):
            offenders += _property_offenders(label, value)
        elif isinstance(value, (staticmethod, classmethod)):
            offenders += _function_offenders(label, value.__func__)
        elif _is_nb_function(value):
            offenders += _function_offenders(label, value)
        elif inspect.isfunction(value):
            # A pure-Python __init__ may be documented by the class docstring's Args section.
            if name == "__init__" and "Args:" in class_doc:
                continue
            offenders += _function_offenders(label, value)
    return offenders


def _compiled_objects():
    return {name: obj for name, obj in vars(core).items() if not name.startswith("_")}


def _python_reexports():
    """The public classes and functions wbid/__init__.py re-exports from its pure-Python modules."""
    return {
        name: obj
        for name, obj in vars(wbid).items()
        if not name.startswith("_")
        and (inspect.isclass(obj) or inspect.isfunction(obj))
        and getattr(obj, "__module__", "").startswith("wbid.")
        and obj.__module__ != core.__name__
    }


def _offenders(objects: dict) -> list:
    offenders = []
    for name, obj in sorted(objects.items()):
        if inspect.isclass(obj):
            offenders += _class_offenders(obj)
        elif _is_nb_function(obj) or inspect.isfunction(obj):
            offenders += _function_offenders(f"{name}()", obj)
    return offenders


def _report(offenders: list) -> str:
    return f"{len(offenders)} without a docstring:\n  " + "\n  ".join(offenders)


def test_compiled_module_is_fully_documented():
    assert _has_doc(core), "wbid._wbid has no module docstring"
    offenders = _offenders(_compiled_objects())
    assert not offenders, _report(offenders)


def test_python_reexports_are_fully_documented():
    objects = _python_reexports()
    assert {"load_robot", "PythonTask"} <= set(objects)
    modules = {obj.__module__ for obj in objects.values()} | {"wbid"}
    offenders = [m for m in sorted(modules) if not _has_doc(__import__(m, fromlist=["_"]))]
    offenders += _offenders(objects)
    assert not offenders, _report(offenders)


# --- plain text -----------------------------------------------------------------------------------

_UNDERSCORE_EMPHASIS = re.compile(r"(?<![A-Za-z0-9_])(__?)(?=[^\s_]).*?(?<=[^\s_])\1(?![A-Za-z0-9_])")


def _doc_texts(objects: dict):
    """(label, docstring text without the signatures) of the objects and their members."""

    def function_texts(label, func):
        if _is_nb_function(func):
            for doc in _overload_docs(func):
                if doc:
                    yield label, doc
        elif func.__doc__:
            yield label, func.__doc__

    for name, obj in sorted(objects.items()):
        if inspect.isclass(obj):
            if obj.__doc__:
                yield obj.__name__, obj.__doc__
            for member, value in vars(obj).items():
                if not _public_member(member):
                    continue
                label = f"{obj.__name__}.{member}"
                if isinstance(value, property) and _is_nb_function(value.fget):
                    yield from function_texts(label, value.fget)
                elif _is_nb_function(value):
                    yield from function_texts(label, value)
        elif _is_nb_function(obj):
            yield from function_texts(f"{name}()", obj)


_HTML_TAG = re.compile(r"<[A-Za-z/!]")


def _markup(text: str) -> list:
    """Markdown markup in a docstring: asterisks, backquotes, emphasis underscores, HTML tags."""
    found = [c for c in "*`" if c in text]
    found += [m.group(0) for m in _UNDERSCORE_EMPHASIS.finditer(text)]
    found += _HTML_TAG.findall(text)
    return found


def test_compiled_docstrings_are_plain_text():
    bad = [f"{label}: {marks}" for label, text in _doc_texts(_compiled_objects()) if (marks := _markup(text))]
    assert not bad, "Markdown markup in docstrings:\n  " + "\n  ".join(bad)


# --- the checks can fail --------------------------------------------------------------------------


def test_checker_reports_missing_docstrings():
    class Undocumented:
        def __init__(self):
            pass

        def method(self):
            pass

        def documented(self):
            """Has one."""

        @property
        def value(self):
            return 0

        @staticmethod
        def make():
            pass

        def __repr__(self):  # other dunders are not checked
            return ""

    assert sorted(_class_offenders(Undocumented)) == [
        "Undocumented",
        "Undocumented.__init__",
        "Undocumented.make",
        "Undocumented.method",
        "Undocumented.value",
    ]


def test_nanobind_doc_parsing():
    """The __doc__ fallback (no __nb_signature__) reads nanobind's layouts."""

    def fake(doc):
        return types.SimpleNamespace(__doc__=doc)

    assert _overload_docs(fake("f(self) -> int")) == [None]
    assert _overload_docs(fake("f(self) -> int\n\nThe f.")) == ["The f."]
    assert _overload_docs(fake("f(self) -> int\nf(self, x: int) -> int\n\nSame doc.")) == ["Same doc."] * 2
    overloaded = (
        "f(self) -> int\nf(self, x: int) -> int\n\nOverloaded function.\n\n"
        "1. ``f(self) -> int``\n\n\n2. ``f(self, x: int) -> int``\n\nWith x."
    )
    assert _overload_docs(fake(overloaded)) == [None, "With x."]
    assert _missing_overloads(fake(overloaded)) == [1]
    # The compiled module's own layout agrees with __nb_signature__.
    for func in (core.PostureTask.set_reference, core.RobotModel.integrate, core.available_solvers):
        assert _overload_docs(fake(func.__doc__)) == [d.strip() if d else None for d in _overload_docs(func)]
    assert _markup("weight * x") == ["*"] and _markup("``ok``") == ["`"]
    assert _markup("a _word_ here") and _markup("Task.__init__(self)")
    assert not _markup("A_qdd qdd + A_tau tau, eps_{k-1}, sum_i f_i, T_i f_i - s_i, name_0, name_1")
    assert _markup("'force:<contact>'") and not _markup("lower <= A y <= upper, l <= C y")
