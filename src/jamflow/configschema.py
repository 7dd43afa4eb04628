"""Checking a campaign config against ``workflow/schemas/config.schema.yaml``.

Both the workflow (``workflow/rules/common.smk``) and ``jamflow plan`` validate with
:func:`validate_config`, so a config gets the same verdict and the same error in both. It
differs from ``snakemake.utils.validate`` in two ways:

* **Defaults fill only what the user left out**, and never inside a mapping of parameter-set
  fields (an object marked ``x-parameter-fields: true`` in the schema: ``sets:`` entries and
  an entry's ``overrides``). Those defaults document the :class:`~jamflow.params.ParameterSet`
  fields' own; written into ``overrides`` they would replace what the entry's set (``sets:``,
  ``base:``) gives.
* **Every parameter field is checked wherever it appears**: the field specs of every object
  marked ``x-parameter-fields`` (types, ranges, enums such as the relaxer's) are merged and
  applied to each such object, so a ``sets:`` entry is checked exactly as ``overrides`` are,
  whichever of them the schema defines a field in (a key marked ``x-local: true``, such as a
  set's ``base``, belongs to its own object only).

:func:`load_yaml` reads a config file and refuses a key given twice in one mapping (PyYAML
keeps the last silently), naming both lines.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

#: the schema keyword that marks a mapping of parameter-set fields
PARAMETER_FIELDS = "x-parameter-fields"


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


def _marked(schema: Any) -> list[dict]:
    """Every object schema marked :data:`PARAMETER_FIELDS`, anywhere in ``schema``."""
    found = []
    if isinstance(schema, dict):
        if schema.get(PARAMETER_FIELDS):
            found.append(schema)
        for value in schema.values():
            found += _marked(value)
    elif isinstance(schema, list):
        for value in schema:
            found += _marked(value)
    return found


def parameter_field_specs(schema: dict) -> dict[str, dict]:
    """The union of the field specs of every :data:`PARAMETER_FIELDS` object (the first
    definition of a field wins; a field defined twice must be defined alike)."""
    specs: dict[str, dict] = {}
    for obj in _marked(schema):
        for name, spec in (obj.get("properties") or {}).items():
            if spec.get("x-local"):
                continue  # a key of this object only (e.g. a set's 'base')
            if name in specs and specs[name] != spec:
                raise ValueError(f"schema: parameter field {name!r} is defined twice, "
                                 "differently")
            specs.setdefault(name, spec)
    return specs


def effective_schema(schema: dict) -> dict:
    """``schema`` with every :data:`PARAMETER_FIELDS` object given all the parameter field
    specs (its own ``properties`` first)."""
    schema = copy.deepcopy(schema)
    specs = parameter_field_specs(schema)
    for obj in _marked(schema):
        props = obj.setdefault("properties", {})
        for name, spec in specs.items():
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
        if isinstance(instance, dict) and not sub.get(PARAMETER_FIELDS):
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
