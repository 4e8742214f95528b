"""The mission form, derived from :class:`simcore.request.MissionRequest` so it never drifts from it.

The request's JSON schema decides each input's kind, range and help text; ``MissionRequest()``
(or a given request) decides its value. The page shows the everyday fields first and every
other leaf of the request in the collapsible "advanced" part, so a field added to the request
appears in the form without touching the dashboard.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from pydantic import TypeAdapter

from simcore import records
from simcore.climates import builtin_names
from simcore.clock import zone_names
from simcore.data import available, load_record
from simcore.request import CLOUD_PRESETS, HHMM, Location, MissionRequest

Kind = Literal["number", "integer", "text", "time", "date", "choice", "boolean", "json"]

#: Times of day ("HH:MM") are strings with this pattern in the request's schema.
_HHMM_PATTERN: str = TypeAdapter(HHMM).json_schema()["pattern"]

#: Labels written out where the field name alone reads poorly (others are derived from the name).
LABELS: dict[str, str] = {
    "label": "Label",
    "location.name": "Place name",
    "location.latitude_deg": "Latitude",
    "location.longitude_deg": "Longitude",
    "location.standard_meridian_deg": "Standard meridian",
    "location.timezone": "Time zone",
    "location.climate": "Climate",
    "location.elevation_m": "Ground elevation",
    "date": "Date",
    "start_time_lst": "Start time (local standard time)",
    "start_time_local": "Start time (clock time in the time zone)",
    "required_duration_min": "Required flight duration",
    "required_probability": "Required probability of success (go/no-go)",
    "clouds.enabled": "Clear sky (no clouds)",
    "clouds.preset": "Cloud type",
    "clouds.mean_cloudy_h": "Mean cloudy duration",
    "clouds.mean_clear_h": "Mean clear duration",
    "design.solar_coverage": "Solar coverage (PV area / wing area)",
    "design.battery_capacity_ah": "Battery capacity",
    "monte_carlo.runs": "Monte Carlo runs",
    "monte_carlo.seed": "Random seed",
    "irradiance.tau_b": "Beam optical depth τ_b",
    "irradiance.tau_d": "Diffuse optical depth τ_d",
    "irradiance.sigma_shift": "σ shift α_σ",
    "clouds.k_dni_min": "k_DNI,min (overrides the cloud type)",
    "clouds.k_dhi_max": "k_DHI,max (overrides the cloud type)",
    "clouds.p_opaque": "P(opaque episode)",
    "clouds.forecast": "Cloud forecast (paste an Open-Meteo response, or edit an hourly table)",
}

#: Name suffix → unit shown next to the input (units live in the request's field names).
UNIT_SUFFIXES: dict[str, str] = {
    "deg": "°",
    "m": "m",
    "h": "h",
    "min": "min",
    "wm2": "W/m²",
    "ah": "Ah",
    "w": "W",
    "ms": "m/s",
    "c": "°C",
    "s": "s",
}

#: Fields whose last word looks like a unit but is not one ("min" of k_DNI,min is "minimum").
UNIT_OVERRIDES: dict[str, str] = {"clouds.k_dni_min": ""}

#: Words of field names written the way the domain writes them.
_WORDS: dict[str, str] = {
    "dni": "DNI",
    "dhi": "DHI",
    "soc": "SoC",
    "agl": "AGL",
    "pv": "PV",
    "ne": "(north, east)",
    "lst": "(LST)",
    "ashrae": "ASHRAE",
    "tau": "τ",
    "rel": "(relative)",
}


@dataclass(frozen=True)
class FormField:
    """One input of the form: a leaf of the request, addressed by its dotted ``name``."""

    name: str
    label: str
    kind: Kind
    value: Any
    nullable: bool = False
    unit: str = ""
    choices: tuple[str, ...] = ()
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: float | None = None
    exclusive_maximum: float | None = None
    pattern: str | None = None
    max_length: int | None = None
    description: str = ""
    inverted: bool = False
    null_label: str = "default"
    suggestions: tuple[str, ...] = ()

    @property
    def input_id(self) -> str:
        return "f-" + self.name.replace(".", "-")

    @property
    def text(self) -> str:
        """The value as the input shows it (empty for null: "the default for this case")."""
        if self.value is None:
            return ""
        if self.kind == "json":
            return json.dumps(self.value)
        if isinstance(self.value, bool):
            return "true" if self.value else "false"
        return str(self.value)

    @property
    def help_text(self) -> str:
        """The field's description as a sentence; symbols that open it (t₀, α_S) keep their case."""
        text = self.description.strip()
        if not text:
            return ""
        first = text.split(" ", 1)[0]
        if first.isascii() and first.isalpha() and len(first) > 1:
            text = text[0].upper() + text[1:]
        return text if text.endswith(".") else text + "."

    @property
    def range_text(self) -> str:
        """The allowed range in words, e.g. ``"0 to 1"`` or ``"> 0 and ≤ 100"``."""
        low = _bound(self.minimum, "≥") or _bound(self.exclusive_minimum, ">")
        high = _bound(self.maximum, "≤") or _bound(self.exclusive_maximum, "<")
        if self.minimum is not None and self.maximum is not None:
            return f"{_number(self.minimum)} to {_number(self.maximum)}"
        return " and ".join(part for part in (low, high) if part)

    @property
    def html_min(self) -> float | None:
        return self.minimum if self.minimum is not None else self.exclusive_minimum

    @property
    def html_max(self) -> float | None:
        return self.maximum if self.maximum is not None else self.exclusive_maximum


@dataclass(frozen=True)
class FormGroup:
    """A block of the request (``clouds``, ``mission.diamond``…) with its fields and sub-blocks."""

    name: str
    title: str
    fields: tuple[FormField, ...] = ()
    groups: tuple[FormGroup, ...] = field(default_factory=tuple)

    def walk(self) -> list[FormField]:
        """Every field of this group and its sub-groups, depth first."""
        out = list(self.fields)
        for group in self.groups:
            out.extend(group.walk())
        return out

    def without(self, names: set[str]) -> FormGroup | None:
        """This group less the fields in ``names``; ``None`` when nothing is left."""
        fields = tuple(f for f in self.fields if f.name not in names)
        groups = tuple(g for g in (sub.without(names) for sub in self.groups) if g is not None)
        if not fields and not groups:
            return None
        return FormGroup(self.name, self.title, fields, groups)


def _number(value: float) -> str:
    return f"{int(value):,}" if float(value).is_integer() else f"{value:g}"


def _bound(value: float | None, sign: str) -> str:
    return "" if value is None else f"{sign} {_number(value)}"


def split_name(name: str) -> tuple[str, str]:
    """Field name → (words, unit): ``"battery_capacity_ah"`` → ``("Battery capacity", "Ah")``."""
    tokens = name.split("_")
    unit = ""
    if len(tokens) > 1 and tokens[-1] in UNIT_SUFFIXES:
        unit = UNIT_SUFFIXES[tokens.pop()]
    words = " ".join(_WORDS.get(t, t) for t in tokens)
    return words[:1].upper() + words[1:] if words[:1].isascii() else words, unit


def _resolve(schema: dict[str, Any], node: dict[str, Any]) -> dict[str, Any]:
    ref = node.get("$ref")
    if ref is None:
        return node
    return schema["$defs"][ref.rsplit("/", 1)[-1]]


def _leaf(name: str, node: dict[str, Any], value: Any, label: str) -> FormField:
    variants = node.get("anyOf", [node])
    nullable = any(v.get("type") == "null" for v in variants)
    concrete = next((v for v in variants if v.get("type") != "null"), {})
    words, unit = split_name(name.rsplit(".", 1)[-1])
    kind: Kind
    choices: tuple[str, ...] = ()
    if "enum" in concrete:
        kind, choices = "choice", tuple(concrete["enum"])
    elif "const" in concrete:
        kind, choices = "choice", (concrete["const"],)
    elif concrete.get("type") == "boolean":
        kind = "boolean"
    elif concrete.get("type") == "integer":
        kind = "integer"
    elif concrete.get("type") == "number":
        kind = "number"
    elif concrete.get("format") == "date":
        kind = "date"
    elif concrete.get("pattern") == _HHMM_PATTERN:
        kind = "time"
    elif concrete.get("type") == "string":
        kind = "text"
    else:
        kind = "json"
    return FormField(
        name=name,
        label=label or words,
        kind=kind,
        value=value,
        nullable=nullable,
        unit="" if kind in ("time", "date") else UNIT_OVERRIDES.get(name, unit),
        choices=choices,
        minimum=concrete.get("minimum"),
        maximum=concrete.get("maximum"),
        exclusive_minimum=concrete.get("exclusiveMinimum"),
        exclusive_maximum=concrete.get("exclusiveMaximum"),
        pattern=concrete.get("pattern") if kind == "text" else None,
        max_length=concrete.get("maxLength"),
        description=node.get("description", ""),
    )


def _group(schema: dict[str, Any], node: dict[str, Any], values: dict[str, Any], prefix: str, title: str) -> FormGroup:
    fields: list[FormField] = []
    groups: list[FormGroup] = []
    for key, child in node["properties"].items():
        name = f"{prefix}{key}"
        target = _resolve(schema, child)
        if target.get("type") == "object" and "properties" in target:
            groups.append(_group(schema, target, values[key], f"{name}.", split_name(key)[0]))
        else:
            fields.append(_leaf(name, child, values[key], LABELS.get(name, "")))
    return FormGroup(prefix.rstrip("."), title, tuple(fields), tuple(groups))


@dataclass(frozen=True)
class MissionForm:
    """The form as the page lays it out: the label, the everyday sections, the advanced rest."""

    label: FormField
    sections: tuple[tuple[str, tuple[FormField, ...]], ...]
    advanced: FormGroup | None

    def fields(self) -> list[FormField]:
        """Every input of the form (each leaf of the request exactly once)."""
        out = [self.label, *(f for _, fields in self.sections for f in fields)]
        return out + (self.advanced.walk() if self.advanced else [])


#: The everyday sections of the form and the fields each one shows.
SECTIONS: tuple[tuple[str, tuple[str, ...]], ...] = (
    (
        "Location",
        (
            "location.name",
            "location.latitude_deg",
            "location.longitude_deg",
            "location.timezone",
            "location.climate",
            "location.elevation_m",
        ),
    ),
    ("Date and time", ("date", "start_time_local", "required_duration_min", "required_probability")),
    (
        "Cloud forecast",
        ("clouds.enabled", "clouds.preset", "clouds.mean_cloudy_h", "clouds.mean_clear_h", "clouds.forecast"),
    ),
    ("Design", ("design.aircraft", "design.solar_coverage", "design.battery_capacity_ah")),
    ("Monte Carlo", ("monte_carlo.runs", "monte_carlo.seed")),
)

#: Booleans the page asks as their opposite ("clear sky?" rather than "clouds enabled?").
INVERTED = frozenset({"clouds.enabled"})


def request_fields(request: MissionRequest | None = None) -> FormGroup:
    """Every leaf of the request as a form field, valued from ``request`` (default: the study's case)."""
    request = request or MissionRequest()
    schema = MissionRequest.model_json_schema()
    return _group(schema, schema, request.model_dump(mode="json"), "", "Mission request")


#: The operator's clock of the default site: the form asks the start as clock time there.
DEFAULT_TIMEZONE = "Europe/Warsaw"
#: Label of the climate choice "no record" (docs/model.md §4.1: Ineichen–Perez with pvlib's Linke climatology).
CLEAR_SKY_CLIMATOLOGY = "clear-sky climatology (Ineichen–Perez, no local bias)"


def form_default_request() -> MissionRequest:
    """The study's default case on the operator's clock: Warsaw's zone, the start as clock time.

    It answers what ``MissionRequest()`` answers: 13:00 CEST on 15 July is 12:00 LST of 15° E.
    """
    zoned = MissionRequest().with_overrides(location={"timezone": DEFAULT_TIMEZONE})
    return zoned.with_overrides(start_time_local=zoned.start_clock().local_hhmm)


def _climate_field(f: FormField, stored: list[str]) -> FormField:
    value = f.value.get("name") if isinstance(f.value, dict) else f.value
    names = [*builtin_names(), *(n for n in stored if n not in builtin_names())]
    if value is not None and value not in names:
        names.append(value)
    return replace(f, kind="choice", choices=tuple(names), value=value, null_label=CLEAR_SKY_CLIMATOLOGY)


def mission_form(
    request: MissionRequest | None = None,
    max_runs: int | None = None,
    stored_climates: list[str] | None = None,
    aircraft_names: Sequence[str] = (),
) -> MissionForm:
    """The form of the new-mission page, valued from ``request`` (default: :func:`form_default_request`).

    ``max_runs`` is the server's own cap on ``monte_carlo.runs`` when it is below the schema's;
    ``stored_climates`` are the names of the stored climate records offered beside the built-in ones;
    ``aircraft_names`` are the aircraft records to choose from (the built-in ones when empty).
    """
    everything = request_fields(request or form_default_request())
    by_name = {f.name: f for f in everything.walk()}
    by_name["location.climate"] = _climate_field(by_name["location.climate"], stored_climates or [])
    by_name["location.timezone"] = replace(by_name["location.timezone"], suggestions=zone_names())
    aircraft = by_name["design.aircraft"]
    if isinstance(aircraft.value, str):
        names = tuple(dict.fromkeys([*(aircraft_names or records.builtin_names()), aircraft.value]))
        by_name[aircraft.name] = replace(aircraft, kind="choice", choices=names)
    runs = by_name["monte_carlo.runs"]
    if max_runs is not None and (runs.maximum is None or max_runs < runs.maximum):
        by_name[runs.name] = replace(runs, maximum=max_runs)
    sections = tuple(
        (title, tuple(replace(by_name[name], inverted=name in INVERTED) for name in names)) for title, names in SECTIONS
    )
    shown = {"label", *(name for _, names in SECTIONS for name in names)}
    return MissionForm(label=by_name["label"], sections=sections, advanced=everything.without(shown))


def location_presets() -> list[dict[str, Any]]:
    """Named sites: the default location, then the site of every other built-in climate record."""
    default = MissionRequest().location
    presets = [default.model_dump(mode="json")]
    for climate in available("climates"):
        if climate == default.climate:
            continue
        site = load_record("climates", climate).get("site")
        if site:
            location = Location(name=climate.replace("_", " ").title(), climate=climate, **site)
            presets.append(location.model_dump(mode="json"))
    return presets


def cloud_presets() -> dict[str, dict[str, float]]:
    """Cloud type → its irradiance modifiers (docs/model.md §4.2), shown beside the choice."""
    return {name: {"k_dni_min": k_dni, "k_dhi_max": k_dhi} for name, (k_dni, k_dhi) in CLOUD_PRESETS.items()}
