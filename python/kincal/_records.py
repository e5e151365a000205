"""Results with named fields: a Record reads its fields as attributes and gives them back as
the kincal program's JSON with to_dict().

    r = kincal.analyze(model, q)
    r.identifiable          # an extra attribute (names, arrays), not in the JSON
    r.identifiability.steps[0].explanation   # nested JSON objects are Records too
    r.to_dict()             # the JSON document, as dicts and lists (a deep copy)
"""

import copy


def _wrap(value, kind):
    if isinstance(value, dict):
        return Record(kind, value)
    if isinstance(value, list) and value and isinstance(value[0], dict):
        return [Record(kind, v) if isinstance(v, dict) else v for v in value]
    return value


class Record:
    """A kincal result: JSON fields (to_dict()) and extra attributes (arrays, models)."""

    __slots__ = ("_kind", "_fields", "_extra")

    def __init__(self, kind, fields, extra=None):
        object.__setattr__(self, "_kind", kind)
        object.__setattr__(self, "_fields", fields)
        object.__setattr__(self, "_extra", dict(extra) if extra else {})

    def __getattr__(self, name):
        extra = object.__getattribute__(self, "_extra")
        if name in extra:
            return extra[name]
        fields = object.__getattribute__(self, "_fields")
        if name in fields:
            return _wrap(fields[name], _kind_of(name))
        raise AttributeError(
            f"{object.__getattribute__(self, '_kind')} has no field '{name}'; "
            f"fields: {', '.join(self.keys())}")

    def __setattr__(self, name, value):
        raise AttributeError(f"{self._kind} is read-only")

    def __getitem__(self, name):
        return self.__getattr__(name)

    def __contains__(self, name):
        return name in self._extra or name in self._fields

    def keys(self):
        """Names of the extra attributes, then of the JSON fields."""
        return list(self._extra) + [k for k in self._fields if k not in self._extra]

    def __dir__(self):
        return sorted(set(self.keys()) | {"to_dict", "keys"})

    def to_dict(self):
        """The JSON fields as dicts, lists, str, int, float, bool and None (a deep copy): for a
        top-level result, what the kincal program writes with --json for the same inputs."""
        return copy.deepcopy(self._fields)

    def __eq__(self, other):
        return isinstance(other, Record) and self._fields == other._fields

    __hash__ = None

    def __repr__(self):
        shown = []
        for key in self.keys()[:6]:
            value = self.__getattr__(key)
            text = repr(value) if not hasattr(value, "shape") else f"array{value.shape}"
            shown.append(f"{key}={text[:40]}")
        more = ", ..." if len(self.keys()) > 6 else ""
        return f"{self._kind}({', '.join(shown)}{more})"


def _kind_of(name):
    return "".join(part.capitalize() for part in name.split("_")) or "Record"
