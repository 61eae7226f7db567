#!/usr/bin/env python3
"""Checks the layout hdmc-view --json printed (tests/viewer/headless_test.sh).

    layout_check.py LAYOUT.json [--items a,b,c] [--scrolls PANEL] [--no-scroll]

Every panel must lie inside the window; every item named in --items must have been drawn and lie
inside its panel (an item scrolled out of view or cut off at the panel's edge fails); with
--no-scroll no panel may scroll, with --scrolls PANEL that panel must (its content is taller).
Prints one line per failure and exits 1 if there was any.
"""
import json
import sys


def inside(inner, outer, slack=0.5):
    return (inner[0] >= outer[0] - slack and inner[1] >= outer[1] - slack
            and inner[2] <= outer[2] + slack and inner[3] <= outer[3] + slack)


def main():
    args = sys.argv[1:]
    path = args.pop(0)
    items, scrolls, no_scroll = [], None, False
    while args:
        a = args.pop(0)
        if a == "--items":
            items = [x for x in args.pop(0).split(",") if x]
        elif a == "--scrolls":
            scrolls = args.pop(0)
        elif a == "--no-scroll":
            no_scroll = True
        else:
            sys.exit("layout_check: unknown argument " + a)
    with open(path) as f:
        layout = json.load(f)
    failures = []
    window = [0, 0, layout["display"][0], layout["display"][1]]
    panels = layout["panels"]
    if not layout.get("loaded"):
        failures.append("nothing was loaded")
    for name, p in panels.items():
        if not inside(p["rect"], window):
            failures.append("panel %s %s is not inside the window %s" % (name, p["rect"], window))
        if no_scroll and p["scroll_max"] > 0:
            failures.append("panel %s scrolls (%.0f px) though the window is large enough"
                            % (name, p["scroll_max"]))
    if scrolls is not None:
        if scrolls not in panels:
            failures.append("panel %s was not drawn" % scrolls)
        elif not panels[scrolls]["scroll_max"] > 0:
            failures.append("panel %s does not scroll though its content is taller" % scrolls)
    for name in items:
        item = layout["items"].get(name)
        if item is None:
            failures.append("item %s was not drawn" % name)
            continue
        panel = panels.get(item["panel"])
        if panel is None:
            failures.append("item %s: its panel %s was not drawn" % (name, item["panel"]))
        elif not inside(item["rect"], panel["rect"]):
            failures.append("item %s %s is not inside panel %s %s"
                            % (name, item["rect"], item["panel"], panel["rect"]))
    for f in failures:
        print("layout_check: " + f, file=sys.stderr)
    sys.exit(1 if failures else 0)


main()
