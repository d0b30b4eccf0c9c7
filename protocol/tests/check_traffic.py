#!/usr/bin/env python3
"""Checks recorded HTTP responses and WebSocket events against protocol/openapi.yaml.

    check_traffic.py [--spec openapi.yaml] TRAFFIC.jsonl...

Each line of a traffic file is one record, written by the integration tests' client:

    {"kind": "http", "method": "GET", "target": "/v1/jobs/…?x=1", "status": 200,
     "content_type": "application/json", "body": "…"}          (body only for text)
    ("body_unavailable": true instead of a body when the recorder could not read it: a browser
    hands none for some responses; path, method, status and media type are still checked)
    {"kind": "ws", "target": "/v1/jobs/…/events", "text": "…"}  (a text frame)
    {"kind": "ws", "target": "…", "binary_bytes": 1234, "png": true}

A ws record may name its connection (`"stream": 3`) when several connections to one target are
recorded into one file (the browser tests' pages): a snapshot's PNG is looked for on its own.

The spec is the contract: a response whose path, method, status or media type the spec does not
document is an error, and every JSON body (every event) is validated with a real JSON Schema
2020-12 validator (python3-jsonschema, formats checked) against the schema the spec gives for it.
A snapshot event must be followed by one binary frame of its `bytes`, a PNG. Exit status 1 and one
line per disagreement (the record, what was expected, where in the body) when anything disagrees.
"""

import argparse
import json
import os
import re
import sys
import urllib.parse

try:
    import jsonschema
    import yaml
except ImportError as missing:
    sys.exit(f"check_traffic: {missing.name} is missing (Debian: python3-jsonschema, python3-yaml; "
             "scripts/install-deps installs them)")

JSON_TYPES = ("application/json", "application/problem+json")
# The dashboard's files are served beside the API and are not part of it.
STATIC_PATH = re.compile(r"^/(|index\.html|[A-Za-z0-9_./-]+\.(js|css|html|svg|png|ico|map))$")


# RFC 3339 section 5.6. Debian's python3-jsonschema checks date-time only with a module Debian does
# not package, so the two formats the spec uses are checked here the same way everywhere.
DATE_TIME = re.compile(r"^\d{4}-\d{2}-\d{2}[Tt]\d{2}:\d{2}:\d{2}(\.\d+)?([Zz]|[+-]\d{2}:\d{2})$")
URI_REFERENCE = re.compile(r"^[^\s<>\"{}|\\^`]*$")


def format_checker():
    checker = jsonschema.FormatChecker()
    checker.checks("date-time")(lambda v: not isinstance(v, str) or bool(DATE_TIME.match(v)))
    checker.checks("uri-reference")(
        lambda v: not isinstance(v, str) or bool(URI_REFERENCE.match(v)))
    return checker


def pointer(*parts):
    escaped = (str(p).replace("~", "~0").replace("/", "~1") for p in parts)
    return "#/" + "/".join(urllib.parse.quote(p, safe="~") for p in escaped)


class Spec:
    def __init__(self, path):
        with open(path, encoding="utf-8") as f:
            self.doc = yaml.load(f, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
        self.templates = []
        for template in self.doc["paths"]:
            regex = re.sub(r"\\\{[^}]+\\\}", "[^/:]+", re.escape(template))
            literal = len(re.sub(r"\{[^}]+\}", "", template))
            self.templates.append((literal, template, re.compile("^" + regex + "$")))
        self.templates.sort(key=lambda t: -t[0])
        self.validators = {}
        self.formats = format_checker()

    def resolve(self, node):
        while isinstance(node, dict) and "$ref" in node and len(node) == 1:
            parts = node["$ref"][2:].split("/")
            node = self.doc
            for part in parts:
                node = node[part.replace("~1", "/").replace("~0", "~")]
        return node

    def template_of(self, path):
        for _, template, regex in self.templates:
            if regex.match(path):
                return template
        return None

    def response(self, template, method, status):
        operation = self.doc["paths"][template].get(method.lower())
        if operation is None:
            return None, None
        responses = operation.get("responses", {})
        for key in (str(status), f"{status // 100}XX", "default"):
            if key in responses:
                return key, self.resolve(responses[key])
        return None, None

    def validate(self, schema_pointer, value):
        """The validation errors of `value` against the schema at `schema_pointer`."""
        validator = self.validators.get(schema_pointer)
        if validator is None:
            root = dict(self.doc)
            root["$ref"] = schema_pointer
            validator = jsonschema.Draft202012Validator(root, format_checker=self.formats)
            self.validators[schema_pointer] = validator
        errors = []
        for error in validator.iter_errors(value):
            errors += self.through_discriminator(error)
        return sorted(errors, key=lambda e: [str(p) for p in e.absolute_path])

    def through_discriminator(self, error):
        """A oneOf with a discriminator fails as one vague error: validate the instance against
        the schema its discriminating property names instead, so the error names the field."""
        discriminator = error.schema.get("discriminator") if isinstance(error.schema, dict) else None
        if error.validator != "oneOf" or not discriminator or not isinstance(error.instance, dict):
            return [error]
        tag = error.instance.get(discriminator["propertyName"])
        target = discriminator.get("mapping", {}).get(tag)
        if target is None:
            error.message = (f"{discriminator['propertyName']} {tag!r} is not one of "
                             f"{sorted(discriminator.get('mapping', {}))}")
            return [error]
        inner = self.validate(target, error.instance)
        for e in inner:
            e.path.extendleft(reversed(error.absolute_path))
        return inner or [error]


def media_type(content_type):
    return (content_type or "").split(";")[0].strip().lower()


def describe(error):
    where = "/" + "/".join(str(p) for p in error.absolute_path)
    return f"at {where}: {error.message}"


def check_http(spec, record):
    method, target, status = record["method"], record["target"], record["status"]
    path = target.split("?")[0]
    name = f"{method} {target} -> {status}"
    template = spec.template_of(path)
    if template is None:
        if STATIC_PATH.match(path) and media_type(record.get("content_type")) not in JSON_TYPES:
            return []
        if status >= 400 and media_type(record.get("content_type")) == "application/problem+json":
            return check_body(spec, name, record, pointer("components", "schemas", "Problem"))
        return [f"{name}: no path of the spec matches {path}"]
    operations = spec.doc["paths"][template]
    head = method == "HEAD" and "head" not in operations and "get" in operations
    if head:
        method = "GET"  # HEAD is GET without the body (RFC 9110 section 9.3.2)
    if method.lower() not in operations:
        # A method the path does not have: 405 naming the allowed ones is the only right answer.
        if status == 405 and media_type(record.get("content_type")) == "application/problem+json":
            return check_body(spec, name, record, pointer("components", "schemas", "Problem"))
        return [f"{name}: {template} has no {method} and the answer is not a 405 problem"]
    key, response = spec.response(template, method, status)
    if response is None:
        return [f"{name}: the spec documents no {status} for {method} {template}"]
    content = response.get("content")
    got = media_type(record.get("content_type"))
    if not content:
        if record.get("body"):
            return [f"{name}: the spec documents no body for {status}, got {got or 'no type'}"]
        return []
    if got not in {media_type(m) for m in content}:
        if not (record.get("body") or record.get("body_bytes") or record.get("body_unavailable")):
            return []
        return [f"{name}: media type {got or 'none'} is not one of {sorted(content)}"]
    if head or record.get("body_unavailable") or got not in JSON_TYPES or \
            "schema" not in content[got]:
        return []
    raw = operations[method.lower()]["responses"][key]
    if "$ref" in raw:
        base = [p.replace("~1", "/").replace("~0", "~") for p in raw["$ref"][2:].split("/")]
        return check_body(spec, name, record, pointer(*base, "content", got, "schema"))
    return check_body(spec, name, record,
                      pointer("paths", template, method.lower(), "responses", key, "content", got,
                              "schema"))


def check_body(spec, name, record, schema_pointer):
    try:
        body = json.loads(record.get("body") or "")
    except ValueError as e:
        return [f"{name}: the body is not JSON ({e})"]
    return [f"{name}: {describe(e)}" for e in spec.validate(schema_pointer, body)]


class EventStreams:
    """Event frames per stream: every text frame an Event, every snapshot followed by its PNG."""

    def __init__(self, spec):
        self.spec = spec
        self.pending_snapshot = {}

    def check(self, record):
        target = record["target"]
        path = target.split("?")[0]
        template = self.spec.template_of(path)
        if template is None:
            return [f"WS {target}: no path of the spec matches {path}"]
        key, response = self.spec.response(template, "GET", 101)
        if response is None:
            return [f"WS {target}: the spec documents no 101 for GET {template}"]
        stream = record.get("stream", target)
        expected = self.pending_snapshot.pop(stream, None)
        if "binary_bytes" in record:
            if expected is None:
                return [f"WS {target}: a binary frame that no snapshot event announced"]
            problems = []
            if record["binary_bytes"] != expected:
                problems.append(f"WS {target}: binary frame of {record['binary_bytes']} bytes "
                                f"after a snapshot of {expected}")
            if not record.get("png"):
                problems.append(f"WS {target}: the snapshot's binary frame is not a PNG")
            return problems
        problems = []
        if expected is not None:
            problems.append(f"WS {target}: a text frame where the snapshot's PNG was due")
        try:
            event = json.loads(record["text"])
        except ValueError as e:
            return problems + [f"WS {target}: a text frame that is not JSON ({e})"]
        schema = pointer("paths", template, "get", "responses", key, "content", "application/json",
                         "schema")
        name = f"WS {target} event {event.get('seq')} ({event.get('type')})"
        problems += [f"{name}: {describe(e)}" for e in self.spec.validate(schema, event)]
        if event.get("type") == "snapshot" and isinstance(event.get("bytes"), int):
            self.pending_snapshot[stream] = event["bytes"]
        return problems


def check_files(spec, paths):
    problems = []
    streams = EventStreams(spec)
    count = 0
    for path in paths:
        with open(path, encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                if not line.strip():
                    continue
                count += 1
                record = json.loads(line)
                found = check_http(spec, record) if record["kind"] == "http" else \
                    streams.check(record)
                problems += [f"{os.path.basename(path)}:{number}: {p}" for p in found]
    return count, problems


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--spec", default=os.path.join(here, "..", "openapi.yaml"))
    parser.add_argument("traffic", nargs="+")
    args = parser.parse_args()
    spec = Spec(args.spec)
    count, problems = check_files(spec, args.traffic)
    for p in problems[:50]:
        print(p)
    if len(problems) > 50:
        print(f"... and {len(problems) - 50} more")
    if problems:
        print(f"check_traffic: {len(problems)} disagreement(s) with {args.spec} in {count} records")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
