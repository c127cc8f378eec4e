"""A read-only dict that pickles (``types.MappingProxyType`` does not), so loaded diagrams
and compiled models can be sent to worker processes."""
from __future__ import annotations


class FrozenDict(dict):
    __slots__ = ()

    def _ro(self, *a, **kw):
        raise TypeError("this mapping is read-only (diagrams and models are immutable; use "
                        "Diagram.with_overrides for a changed copy)")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = _ro
    __ior__ = _ro

    def __reduce__(self):
        return (FrozenDict, (dict(self),))

    def __hash__(self):  # immutable, so hashable when its values are
        return hash(tuple(sorted(self.items(), key=repr)))
