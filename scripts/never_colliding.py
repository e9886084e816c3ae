"""Find the link pairs of a robot's sphere model that never touch each other anywhere in its
joint limits, and write them into the sphere data (``never_colliding``): the self-collision
test skips them. The MoveIt setup assistant's practice: a pair in contact in none of many
random configurations (here 100,000, uniform in the limits) is taken as one the kinematics
keeps apart. Run after ``fit_spheres.py``:

    python scripts/never_colliding.py [--samples N] [--seed S]
"""

from __future__ import annotations

import argparse
import json
import re
from dataclasses import replace

import numpy as np

from shycobra_cli.worlds.kitchen.arm import KitchenArm
from shycobra_cli.worlds.kitchen.scene import default_scene
from shycobra_cli.worlds.robots.collision import Boxes
from shycobra_cli.worlds.robots.registry import DEFAULT, robot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--robot", default=DEFAULT, help="a registered robot's name")
    args = parser.parse_args()
    spec = robot(args.robot)
    data = json.loads(spec.spheres.read_text())
    data.pop("never_colliding", None)
    arm = KitchenArm.load(default_scene(), spec, never_colliding=False)
    model, links = arm.model, arm.chain.description.links
    q = np.random.default_rng(args.seed).uniform(arm.lower, arm.upper, (args.samples, arm.dof))
    name = {k: links[k] if k >= 0 else arm.chain.description.root for k in range(-1, len(links))}
    never = []
    for a, b in model.self_pairs - 1:
        pair = replace(model, self_pairs=np.array([[a + 1, b + 1]]))
        if not np.any(pair.penetration(q, Boxes.empty()) > 0.0):
            never.append([name[int(a)], name[int(b)]])
    data["never_colliding"] = {
        "pairs": never,
        "samples": args.samples,
        "generated_by": f"scripts/never_colliding.py --samples {args.samples} --seed {args.seed}",
    }
    text = json.dumps(data, indent=1)
    # a sphere, a pair, a link's fit on one line, as fit_spheres.py writes them
    flat = r"([\[{])\s+([^\[\]{}]*?)\s+([\]}])"
    text = re.sub(flat, lambda m: m[1] + re.sub(r"\s+", " ", m[2]) + m[3], text)
    spec.spheres.write_text(text + "\n")
    print(f"{len(never)} of {len(model.self_pairs)} link pairs never touch in {args.samples} "
          f"random configurations -> {spec.spheres}")  # fmt: skip


if __name__ == "__main__":
    main()
