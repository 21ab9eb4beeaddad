"""`playroom sim ...` and `playroom bench sim`: the simulator's command-line entry points."""

from __future__ import annotations

import argparse
import json
import sys


def register_cli(sub, bench) -> None:
    """Adds the simulator's subcommands to the `playroom` parser."""
    sim = sub.add_parser("sim", help="the MuJoCo Playroom: contact sheet, room views, demo")
    sim_sub = sim.add_subparsers(dest="sim_command", metavar="ACTION")
    sim.set_defaults(handler=lambda args: sim.print_help() or 2)

    cat = sim_sub.add_parser("catalogue", help="render a contact sheet of every object and furniture type")
    cat.add_argument("--out", default="catalogue.png", help="PNG to write (default: catalogue.png)")
    cat.add_argument(
        "--scale", type=int, default=3, help="nearest-neighbour upscaling for people (1 = 96x72 tiles)"
    )
    cat.set_defaults(handler=_catalogue)

    room = sim_sub.add_parser("room", help="render a room's first-person and overhead views, print its spec")
    room.add_argument("--seed", type=int, default=0)
    room.add_argument("--out", default="room", help="directory for the PNGs (default: room/)")
    room.add_argument("--json", action="store_true", help="print the RoomSpec JSON")
    room.set_defaults(handler=_room)

    demo = sim_sub.add_parser("demo", help="headless demo: a short walk in a room, frames written as PNGs")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--steps", type=int, default=90)
    demo.add_argument("--out", default="out/demo")
    demo.set_defaults(handler=_demo)

    b = bench.add_parser("sim", help="simulator throughput and overhead over bare MuJoCo")
    b.add_argument("--quick", action="store_true", help="fewer steps per room (finishes in under 30 s)")
    b.add_argument("--json", action="store_true", help="print one JSON object only")
    b.set_defaults(handler=_bench)


def _catalogue(args: argparse.Namespace) -> int:
    from sim.contact_sheet import save_contact_sheet

    path = save_contact_sheet(args.out, scale=args.scale)
    print(f"wrote {path}")
    return 0


def _write_png(path, image) -> None:
    import cv2

    if not cv2.imwrite(str(path), image[:, :, ::-1]):
        raise OSError(f"could not write {path}")


def _room(args: argparse.Namespace) -> int:
    from pathlib import Path

    from sim import Playroom, SimConfig, sample_room

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    spec = sample_room(args.seed)
    world = Playroom(SimConfig(viewer_size=(480, 360)))
    observations = world.reset(spec)
    for role, obs in observations.items():
        _write_png(out / f"{role}_96x72.png", obs.rgb)
        _write_png(out / f"{role}.png", world.render_view(role))
    _write_png(out / "overhead.png", world.render_view("overhead"))
    if args.json:
        print(spec.to_json())
    print(f"wrote {out}/{{setter,solver}}_96x72.png, {out}/{{setter,solver,overhead}}.png")
    return 0


def _demo(args: argparse.Namespace) -> int:
    from pathlib import Path

    import numpy as np

    from sim import AvatarAction, Playroom, SimConfig, sample_room

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    world = Playroom(SimConfig(viewer_size=(480, 360)))
    spec = sample_room(args.seed)
    world.reset(spec)
    # A slow look around, then a walk forward: enough to see the room from the solver's seat.
    for step in range(args.steps):
        look = (0.35, 0.0) if step < args.steps // 2 else (0.05, -0.02)
        move = 0 if step < args.steps // 2 else 1
        obs = world.step({"solver": AvatarAction(move=move, look=look)})
        if step % 15 == 0 or step == args.steps - 1:
            _write_png(out / f"solver_{step:04d}.png", obs["solver"].rgb)
    _write_png(out / "solver_view.png", world.render_view("solver"))
    _write_png(out / "overhead.png", world.render_view("overhead"))
    strip = np.concatenate([obs["solver"].rgb, obs["setter"].rgb], axis=1)
    _write_png(out / "first_person_96x72.png", strip)
    print(f"room seed {args.seed}: {len(spec.furniture)} furniture, {len(spec.objects)} objects")
    print(f"first-person image: {out / 'solver_view.png'}")
    print(f"overhead map:       {out / 'overhead.png'}")
    print(f"frames every 0.5 s: {out}/solver_*.png")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from sim.bench import run

    result = run(quick=args.quick)
    if args.json:
        json.dump(result, sys.stdout)
        print()
    else:
        for key, value in result.items():
            print(f"{key:32s} {value}")
    return 0
