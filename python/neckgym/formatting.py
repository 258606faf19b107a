"""How numbers and response channels read in the markdown reports and plots of
``neckgym.training`` and of the checkout's ``studies`` (not installed)."""

from __future__ import annotations

from typing import Optional

# the quantity and unit a response column's name ends in (every column names its unit)
_QUANTITIES = (
    ("_rot_accel_rad_s2", "angular acceleration", "rad/s²"),
    ("_accel_g", "acceleration", "g"),
    ("_rot_deg", "rotation", "deg"),
    ("_disp_mm", "displacement", "mm"),
)


def fmt(x: Optional[float], digits: int = 3) -> str:
    """A number for a report, '—' for none."""
    return "—" if x is None else f"{x:.{digits}f}"


def channel_label(channel: str, displacement: str = "displacement") -> str:
    """An axis label read from a response column's name: ``head_y_rot_deg`` -> "head y rotation
    (deg)"; `displacement` names what a ``_disp_mm`` column measures."""
    for suffix, quantity, unit in _QUANTITIES:
        if channel.endswith(suffix):
            body, axis = channel[: -len(suffix)].rsplit("_", 1)
            what = displacement if quantity == "displacement" else quantity
            return f"{body.replace('_', ' ')} {axis} {what} ({unit})"
    raise ValueError(f"{channel!r}: no known quantity suffix ({', '.join(s for s, *_ in _QUANTITIES)})")
