#!/usr/bin/env python3
"""The UDP twin of a ROS 2 config, for comparing the two links on one
scenario: the same file with its [plant] (kind "ros2") made an external
plant whose [plant.robot] is the robot the ROS 2 config describes, its
[ros2] table dropped and a [link] on --listen.

    python udp_config.py config/ros2_kinematic.toml OUT.toml [--listen 127.0.0.1:7600]
"""

import argparse
import sys
import tomllib


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise ValueError(f"no TOML for {v!r}")


def section_of(line):
    s = line.strip()
    if s.startswith("[") and not s.startswith("[["):
        return s.strip("[]").split("#")[0].strip().strip("]").strip()
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("config")
    ap.add_argument("out")
    ap.add_argument("--listen", default="127.0.0.1:7600")
    args = ap.parse_args()
    text = open(args.config).read()
    cfg = tomllib.loads(text)
    plant = cfg.get("plant", {})
    if plant.get("kind") != "ros2":
        sys.exit(f"udp_config.py: {args.config} has no ROS 2 plant")
    robot = dict(plant.get("robot", {}))
    robot.setdefault("kind", cfg["model"]["kind"])
    for k, v in plant.items():
        if k not in ("kind", "robot") and not isinstance(v, dict):
            robot.setdefault(k, v)
    link = dict(cfg.get("link", {}))
    link["listen"] = args.listen
    link.setdefault("allow", [args.listen.rsplit(":", 1)[0]])
    link.setdefault("timeout", 0.02)

    kept, dropping = [], False
    for line in text.splitlines():
        sec = section_of(line)
        if sec is not None:
            dropping = sec.split(".")[0] in ("plant", "ros2", "link")
        if not dropping:
            kept.append(line)
    out = kept + ["", '[plant]', 'kind = "external"', "", "[plant.robot]"]
    out += [f"{k} = {toml_value(v)}" for k, v in robot.items()]
    out += ["", "[link]"] + [f"{k} = {toml_value(v)}" for k, v in link.items()]
    with open(args.out, "w") as f:
        f.write("\n".join(out) + "\n")
    tomllib.load(open(args.out, "rb"))  # what we wrote must read back


if __name__ == "__main__":
    main()
