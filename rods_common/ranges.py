"""Lists of numbers on the command line: 'start:stop:step' (stop included) or 'a,b,c'."""
from __future__ import annotations

import math

#: the longest list a command accepts
MAX_VALUES = 10000


def parse_values(text: str, name: str, lo: float, hi: float) -> list[float]:
    """The values of ``text`` (each in [lo, hi]); ValueError naming ``name`` otherwise."""
    try:
        if ":" in text:
            a, b, s = (float(x) for x in text.split(":"))
            if not all(map(math.isfinite, (a, b, s))) or s <= 0 or b < a or (b - a) / s > MAX_VALUES:
                raise ValueError
            n = int(round((b - a) / s))
            vals = [round(a + k * s, 10) for k in range(n + 1) if a + k * s <= b + 1e-9]
        else:
            vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{name} must be 'start:stop:step' (finite, step > 0, at most {MAX_VALUES} "
                         f"values) or a comma list, got {text!r}") from None
    if not vals or len(vals) > MAX_VALUES or any(not (lo <= v <= hi) for v in vals):
        raise ValueError(f"{name} must hold 1 to {MAX_VALUES} values in [{lo:g}, {hi:g}], got {text!r}")
    return vals
