"""``mjws view``: the live 3-D viewer (:mod:`mjws.viewer.live`) on viser, until Ctrl-C."""

from __future__ import annotations

import argparse
import socket
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from mjws.core.io import check_input_file
from mjws.errors import ArgumentError

__all__ = ["check_host", "cmd_view", "start_viewer"]

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def _found(path: str | None) -> str | None:
    return path if path and Path(path).is_file() else None


def _inputs(args: argparse.Namespace) -> dict[str, Any]:
    """Every input read and checked (before the server starts): the arm and what is to be shown with it."""
    from mjws.dexterity.map import DexterityMap
    from mjws.formats.load import load_robot
    from mjws.placement.cell import load_cell
    from mjws.placement.tasks import load_tasks
    from mjws.viewer.live import load_placement

    for path in (args.map, args.tasks, args.scene, args.placement):
        if path:
            check_input_file(path)
    robot = load_robot(args.robot)
    placement = load_placement(args.placement, robot) if args.placement else None
    tasks_file, scene_file = args.tasks, args.scene
    if placement is not None:  # the files the placement names, where they are found from here
        tasks_file = tasks_file or _found(placement.tasks_file)
        scene_file = scene_file or _found(placement.scene_file)
    dmap = DexterityMap.load(args.map, robot) if args.map else None
    tasks = load_tasks(tasks_file) if tasks_file else None
    reached = None
    if tasks is not None and placement is not None:
        if len(placement.reached) != len(tasks):
            raise ArgumentError(f"{args.placement}: {len(placement.reached)} tasks, but {tasks_file} holds "
                                f"{len(tasks)}")  # fmt: skip
        reached = list(placement.reached)
    elif tasks is not None and dmap is not None:  # the mount at the world's origin: task poses are mounting-frame
        reached = [bool(r) for r in np.atleast_1d(dmap.reached(tasks.poses))]
    envelope = None
    if args.envelope:
        from mjws.workspace.sampling import sample_workspace

        print(f"mjws view: sampling {robot.name}'s workspace for its envelope ...", file=sys.stderr, flush=True)
        envelope = sample_workspace(robot, args.samples, seed=0).envelope()
    return {"robot": robot, "envelope": envelope, "dmap": dmap, "cell": load_cell(scene_file) if scene_file else None,
            "tasks": None if tasks is None else tasks.poses, "reached": reached, "placement": placement}  # fmt: skip


def check_host(host: str) -> None:
    """Refuses an address this machine cannot listen on (viser would try port after port on it, forever)."""
    try:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
        family, kind, proto, _, addr = infos[0]
        with socket.socket(family, kind, proto) as s:
            s.bind(addr)
    except (OSError, UnicodeError, IndexError) as exc:
        raise ArgumentError(f"--host {host}: cannot listen on it ({exc}); 127.0.0.1 is this machine only, "
                            "0.0.0.0 every interface") from None  # fmt: skip


def start_viewer(args: argparse.Namespace) -> tuple[Any, Any]:
    """The viser server on ``--host``/``--port`` with the scene of ``args``: ``(server, viewer)``."""
    check_host(args.host)
    content = _inputs(args)
    try:
        import viser
    except ImportError:
        raise ArgumentError("mjws view needs viser: pip install 'mjws[view]'") from None
    from mjws.viewer.live import Viewer

    server = viser.ViserServer(host=args.host, port=args.port, label=f"mjws: {content['robot'].name}", verbose=False)
    try:
        viewer = Viewer(server, **content)
    except BaseException:
        server.stop()
        raise
    return server, viewer


def cmd_view(args: argparse.Namespace) -> int:
    server, _viewer = start_viewer(args)
    try:
        host = args.host if args.host not in ("0.0.0.0", "::") else "127.0.0.1"
        url = f"http://{'[' + host + ']' if ':' in host else host}:{server.get_port()}"
        print(f"mjws view: {url}  (Ctrl-C ends it)", flush=True)
        if args.host not in LOOPBACK:
            print(f"mjws: warning: listening on {args.host}: anyone who can reach this machine can open the viewer "
                  "(no password)", file=sys.stderr, flush=True)  # fmt: skip
        while True:
            time.sleep(3600)
    finally:
        server.stop()
