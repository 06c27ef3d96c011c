"""Lists of numbers on the command line: 'start:stop:step' (stop included) or 'a,b,c'."""
from __future__ import annotations


def parse_values(text: str, name: str, lo: float, hi: float) -> list[float]:
    """The values of ``text`` (each in [lo, hi]); ValueError naming ``name`` otherwise."""
    try:
        if ":" in text:
            a, b, s = (float(x) for x in text.split(":"))
            if s <= 0 or b < a:
                raise ValueError
            n = int(round((b - a) / s))
            vals = [round(a + k * s, 10) for k in range(n + 1) if a + k * s <= b + 1e-9]
        else:
            vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{name} must be 'start:stop:step' or a comma list, got {text!r}") from None
    if not vals or any(not (lo <= v <= hi) for v in vals):
        raise ValueError(f"{name} must lie in [{lo:g}, {hi:g}], got {text!r}")
    return vals
