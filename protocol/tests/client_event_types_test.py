#!/usr/bin/env python3
"""The clients' event types are the document's: the dashboard's EventType
(clients/web/ui/event_types.js) and the Python client's (clients/python/easel_client.py) list
exactly the types of Event's discriminator in protocol/openapi.yaml, and neither client spells a
type anywhere else (so a renamed or new type is one edit per client, and this test names it).

    client_event_types_test.py <source dir>
"""

import glob
import os
import re
import sys
import unittest

import yaml

SOURCE = os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else
                         os.path.join(os.path.dirname(__file__), "..", ".."))


def spec_types():
    with open(os.path.join(SOURCE, "protocol", "openapi.yaml"), encoding="utf-8") as f:
        spec = yaml.safe_load(f)
    return set(spec["components"]["schemas"]["Event"]["discriminator"]["mapping"])


def read(*parts):
    with open(os.path.join(SOURCE, *parts), encoding="utf-8") as f:
        return f.read()


def js_types():
    text = read("clients", "web", "ui", "event_types.js")
    body = text[text.index("Object.freeze({"):text.index("});")]
    return set(re.findall(r":\s*'([^']+)'", body))


def python_types():
    text = read("clients", "python", "easel_client.py")
    body = text[text.index("class EventType:"):]
    body = body[:body.index("\n\n\n")]
    return set(re.findall(r'^\s+[A-Z_]+ = "([^"]+)"', body, re.M))


class ClientEventTypes(unittest.TestCase):
    def test_the_dashboard_lists_the_documents_types(self):
        self.assertEqual(js_types(), spec_types())

    def test_the_python_client_lists_the_documents_types(self):
        self.assertEqual(python_types(), spec_types())

    def test_no_client_spells_a_type_outside_its_list(self):
        types = "|".join(re.escape(t) for t in sorted(spec_types(), key=len, reverse=True))
        js = re.compile(r"(?:type\s*[!=]==?\s*|case\s+)'(%s)'" % types)
        py = re.compile(r'(?:kind|\["type"\])\s*[!=]=\s*"(%s)"' % types)
        found = []
        for path in sorted(glob.glob(os.path.join(SOURCE, "clients", "web", "ui", "*.js"))):
            if path.endswith("event_types.js"):
                continue
            found += [f"{os.path.basename(path)}: '{m}'" for m in js.findall(read(path))]
        for path in [os.path.join(SOURCE, "clients", "python", "easel_client.py"),
                     *glob.glob(os.path.join(SOURCE, "clients", "python", "examples", "*.py"))]:
            found += [f"{os.path.basename(path)}: \"{m}\"" for m in py.findall(read(path))]
        self.assertEqual(found, [], "event types spelled outside EventType")


if __name__ == "__main__":
    unittest.main()
