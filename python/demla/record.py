"""Records: the JSON a demla run writes, as plain Python objects with the JSON's names."""
import json


class Record:
    """A JSON object with attribute access: ``r.failures[0].c_over_gammaH`` reads the key of
    the same name, in the JSON's units. ``r["key"]`` and ``"key" in r`` work too;
    ``to_dict()`` gives the plain dicts and lists back. Picklable."""

    __slots__ = ("_data",)

    def __init__(self, data):
        object.__setattr__(self, "_data", dict(data))

    def __getattr__(self, name):
        try:
            return wrap(self._data[name])
        except KeyError:
            raise AttributeError(f"record has no key '{name}' (keys: {', '.join(self._data)})") from None

    def __getitem__(self, key):
        return wrap(self._data[key])

    def __contains__(self, key):
        return key in self._data

    def __iter__(self):
        return iter(self._data)

    def keys(self):
        return self._data.keys()

    def get(self, key, default=None):
        return wrap(self._data.get(key, default))

    def to_dict(self):
        return json.loads(json.dumps(self._data))

    def __eq__(self, other):
        return isinstance(other, Record) and self._data == other._data

    def __getstate__(self):
        return self._data

    def __setstate__(self, state):
        object.__setattr__(self, "_data", state)

    def __dir__(self):
        return list(self._data)

    def __repr__(self):
        keys = ", ".join(list(self._data)[:8])
        more = ", ..." if len(self._data) > 8 else ""
        return f"Record({keys}{more})"


def wrap(value):
    """A JSON value as a Record (objects), a list of wrapped values (arrays), or itself."""
    if isinstance(value, dict):
        return Record(value)
    if isinstance(value, list):
        return [wrap(v) for v in value]
    return value


def from_text(text):
    """The record in a JSON text."""
    return Record(json.loads(text))


def load(path):
    """The record in a JSON file (cliff.json, biaxial.json, report.json, bound.json, ...)."""
    with open(path, encoding="utf-8") as f:
        return Record(json.load(f))
