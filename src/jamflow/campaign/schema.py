"""Checking a campaign config against ``workflow/schemas/config.schema.yaml``.

Both the workflow (``workflow/rules/common.smk``) and ``jamflow plan`` validate with
:func:`validate_config`, so a config gets the same verdict and the same error in both. It
differs from ``snakemake.utils.validate`` in two ways:

* **Defaults fill only what the user left out**, and never in an object marked
  ``x-fill-defaults: false``: the layers whose fields fall back to a lower layer, not to the
  schema (``sets:`` entries and an entry's ``overrides`` fall back to the set and its
  ``base``; an entry's ``analysis`` to the global ``analysis:``). Written into ``overrides``,
  the defaults, which document the :class:`~jamflow.params.ParameterSet` fields' own, would
  replace what the entry's set gives.
* **Every field is checked wherever it appears**: the objects of one ``x-field-group``
  (``parameters``: ``sets:`` entries and ``overrides``; ``analysis``: the global and each
  entry's) are each checked with the field specs of all of them (types, ranges, enums such as
  the relaxer's), whichever of them the schema defines a field in; a property marked
  ``x-local: true`` (a set's ``base``) belongs to its own object only.

:func:`load_yaml` reads a config file and refuses a key given twice in one mapping (PyYAML
keeps the last silently), naming both lines.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

#: the schema keyword that puts an object's fields in a group: every object of a group is
#: checked with the field specs of all of them (``parameters``: a set's fields under ``sets:``
#: and ``overrides``; ``analysis``: the global ``analysis:`` and an entry's)
FIELD_GROUP = "x-field-group"
#: ``x-fill-defaults: false``: the defaults of this object's fields are not filled in (a field
#: left out takes its value from a lower layer: the entry's set, the global analysis)
FILL_DEFAULTS = "x-fill-defaults"
#: ``x-local: true`` on a property: it belongs to its own object, not to the field group
LOCAL = "x-local"


class ConfigSchemaError(ValueError):
    """A config the schema refuses; the message names the key (dotted path)."""


def load_yaml(path: str | Path) -> Any:
    """A YAML file's content; a mapping key given twice is an error naming both lines."""
    import yaml

    path = Path(path)

    class Loader(yaml.SafeLoader):
        pass

    def mapping(loader, node, deep=False):
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            line = key_node.start_mark.line + 1
            try:
                hash(key)
            except TypeError:
                continue  # PyYAML's own error follows
            if key in seen:
                raise ConfigSchemaError(
                    f"{path}:{line}: key {key!r} given twice in one mapping (lines "
                    f"{seen[key]} and {line}); keep one")
            seen[key] = line
        return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)

    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    try:
        return yaml.load(path.read_text(), Loader=Loader)  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as exc:
        raise ConfigSchemaError(f"{path}: not valid YAML: {exc}") from None


def load_schema(path: str | Path) -> dict:
    import yaml

    return yaml.safe_load(Path(path).read_text())


#: the field group of the analysis settings (the global ``analysis:`` and each entry's)
ANALYSIS_GROUP = "analysis"


def _grouped_as(schema: Any, group: str) -> bool:
    return any(obj[FIELD_GROUP] == group for obj in _grouped(schema))


def _grouped(schema: Any) -> list[dict]:
    """Every object schema with a :data:`FIELD_GROUP`, anywhere in ``schema``."""
    found = []
    if isinstance(schema, dict):
        if schema.get(FIELD_GROUP):
            found.append(schema)
        for value in schema.values():
            found += _grouped(value)
    elif isinstance(schema, list):
        for value in schema:
            found += _grouped(value)
    return found


def field_group_specs(schema: dict) -> dict[str, dict[str, dict]]:
    """group -> field -> spec: the union of the field specs of every object of each group (a
    field defined in two objects of a group must be defined alike). The ``analysis`` group
    starts from the settings' own specs (:func:`jamflow.analysis.options.schema_properties`):
    they are declared there, not in the schema file."""
    from jamflow.analysis.options import schema_properties

    groups: dict[str, dict[str, dict]] = {}
    if _grouped_as(schema, ANALYSIS_GROUP):
        groups[ANALYSIS_GROUP] = schema_properties()
    for obj in _grouped(schema):
        specs = groups.setdefault(obj[FIELD_GROUP], {})
        for name, spec in (obj.get("properties") or {}).items():
            if spec.get(LOCAL):
                continue  # a key of this object only (e.g. a set's 'base')
            if name in specs and specs[name] != spec:
                raise ValueError(f"schema: field {name!r} of group {obj[FIELD_GROUP]!r} is "
                                 "defined twice, differently")
            specs.setdefault(name, spec)
    return groups


def parameter_field_specs(schema: dict) -> dict[str, dict]:
    """The specs of the parameter-set fields (group ``parameters``)."""
    return field_group_specs(schema).get("parameters", {})


def effective_schema(schema: dict) -> dict:
    """``schema`` with every object of a field group given all the group's field specs (its
    own ``properties`` first)."""
    schema = copy.deepcopy(schema)
    groups = field_group_specs(schema)
    for obj in _grouped(schema):
        props = obj.setdefault("properties", {})
        for name, spec in groups[obj[FIELD_GROUP]].items():
            props.setdefault(name, copy.deepcopy(spec))
    return schema


def _dotted(path) -> str:
    return ".".join(str(p) for p in path) or "(top level)"


def validate_config(config: dict, schema: dict | str | Path, source: str = "config") -> dict:
    """Validate ``config`` in place, filling in defaults (see the module docstring); raise
    :class:`ConfigSchemaError` naming the key of the first problem. Returns ``config``."""
    import jsonschema

    if not isinstance(config, dict):
        raise ConfigSchemaError(f"{source}: a config is a mapping of keys, got "
                                f"{type(config).__name__}")
    if not isinstance(schema, dict):
        schema = load_schema(schema)
    schema = effective_schema(schema)
    validator_cls = jsonschema.validators.validator_for(schema)
    properties = validator_cls.VALIDATORS["properties"]

    def fill_defaults(validator, props, instance, sub):
        if isinstance(instance, dict) and sub.get(FILL_DEFAULTS, True):
            for key, spec in props.items():
                if "default" in spec and key not in instance:
                    instance[key] = copy.deepcopy(spec["default"])
        yield from properties(validator, props, instance, sub)

    filling = jsonschema.validators.extend(validator_cls, {"properties": fill_defaults})
    errors = sorted(filling(schema).iter_errors(config),
                    key=lambda e: (len(e.absolute_path), _dotted(e.absolute_path)))
    if errors:
        exc = jsonschema.exceptions.best_match(errors)
        where = _dotted(exc.absolute_path)
        raise ConfigSchemaError(f"{source}: {where}: {exc.message}")
    return config
