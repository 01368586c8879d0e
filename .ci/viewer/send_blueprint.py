"""Send blueprint files to a running viewer's gRPC proxy, each made the active blueprint.

`python send_blueprint.py URL` (URL as `rerun+http://127.0.0.1:PORT/proxy`) reads one .rbl
path per line from stdin, sends it, and answers `sent PATH` (or `error PATH: reason`) on
stdout. capture.js keeps one of these running to switch one open web viewer from shot to
shot without reloading the page or starting Python each time.
"""

from __future__ import annotations

import sys

import rerun.experimental as rrx
import rerun_bindings as bindings

import layout


def send(url: str, rbl: str) -> None:
    reader = rrx.RrdReader(rbl)
    blueprints = reader.blueprints()
    if not blueprints:
        raise ValueError("no blueprint store")
    stream = layout.blueprint_stream(reader, blueprints[0])
    # Sends what the stream holds, then its activation (make_active, not make_default).
    bindings.connect_grpc_blueprint(url, True, False, stream.to_native())


def main(url: str) -> int:
    print("ready", flush=True)
    for line in sys.stdin:
        rbl = line.strip()
        if not rbl:
            continue
        try:
            send(url, rbl)
            print(f"sent {rbl}", flush=True)
        except (OSError, ValueError, RuntimeError) as error:
            print(f"error {rbl}: {error}", flush=True)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: send_blueprint.py URL  (then one .rbl path per line on stdin)", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
