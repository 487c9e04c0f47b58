"""Writes docs/guide/python-api.md, the Python module's reference, from its docstrings (the
one source): every public function and class of demla, demla.compare, demla.ensemble,
demla.record, demla.runfile and demla.errors with its signature. The tests check that the
committed file equals what this prints (tests/python/test_api_doc.py).
Usage: PYTHONPATH=build/release/python /usr/bin/python3 scripts/python_api_doc.py > docs/guide/python-api.md"""
import inspect

import demla

MODULES = [("demla", demla, demla.__all__), ("demla.compare", demla.compare, None),
           ("demla.ensemble", demla.ensemble, None), ("demla.record", demla.record, ["Record", "load"]),
           ("demla.runfile", demla.runfile, ["RunFile"]), ("demla.errors", demla.errors, ["InputError"])]
SKIP = {"compare", "ensemble", "RunFile", "Record", "load", "InputError", "open_run"}


def entries(mod, names):
    if names is None:
        names = [n for n, v in vars(mod).items()
                 if not n.startswith("_") and (inspect.isfunction(v) or inspect.isclass(v)) and v.__module__ == mod.__name__]
    for n in names:
        v = getattr(mod, n)
        if inspect.isfunction(v) or inspect.isclass(v):
            yield n, v


def main():
    out = ["# demla from Python: reference", "",
           "Generated from the docstrings by `scripts/python_api_doc.py` (do not edit; the tests check it is current).",
           "The guide: [python.md](python.md).", ""]
    for title, mod, names in MODULES:
        out += [f"## {title}", "", inspect.cleandoc(mod.__doc__ or ""), ""]
        for n, v in entries(mod, names):
            if title == "demla" and n in SKIP:
                continue
            sig = str(inspect.signature(v)) if inspect.isfunction(v) else ""
            kind = "class " if inspect.isclass(v) else ""
            out += [f"### `{kind}{title}.{n}{sig}`", "", inspect.cleandoc(v.__doc__ or "(no docstring)"), ""]
            if inspect.isclass(v):
                for m, f in vars(v).items():
                    if not m.startswith("_") and (inspect.isfunction(f) or isinstance(f, property)) and f.__doc__:
                        s = str(inspect.signature(f)) if inspect.isfunction(f) else ""
                        out += [f"- `{m}{s}`: " + " ".join(inspect.cleandoc(f.__doc__).split()), ""]
    print("\n".join(out).rstrip() + "\n", end="")


if __name__ == "__main__":
    main()
