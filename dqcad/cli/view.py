"""`dqcad view`: the model in the browser, with live reload, parameter inputs and downloads."""

from __future__ import annotations

import argparse
import sys
import time

from dqcad.cli.common import (
    EXIT_OK,
    UsageError,
    add_assignments,
    check_model_path,
    check_output_dir,
    positive_float,
)

EXAMPLES = """\
examples:
  dqcad view spring.py                       # opens http://127.0.0.1:PORT/ in the browser
  dqcad view spring.py -P turns=8 --port 8765 --no-browser
  dqcad view spring.py --html spring.html    # one self-contained page, no server

The server listens on 127.0.0.1 only and runs the model's code on this machine, exactly as
'dqcad build' does. It rebuilds when the model or a module beside it that it imports changes.
Stop it with Ctrl-C.
"""


#: The sub-command's name and help texts (the keywords of ``command_parser``).
COMMAND = dict(
    name="view",
    help="show a model in the browser: frames, twist and fold maps, live reload",
    description="Serve a page showing MODEL.py on 127.0.0.1, rebuilt whenever the file (or "
    "a local module it imports) changes; inputs on the page set the parameters.",
    epilog=EXAMPLES,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``dqcad view``:``-P``, ``--port``, ``--host``, ``--no-browser``,
    ``--timeout``, ``--memory-limit``, ``--poll`` and ``--html``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser :func:`~dqcad.cli.common.command_parser` made from :data:`COMMAND`.
    """
    add_assignments(parser, "set a model parameter (repeatable); the page starts from these values")
    parser.add_argument(
        "--port", type=int, default=0, metavar="N", help="port to listen on (default: a free one)"
    )
    parser.add_argument(
        "--host",
        default="127.0.0.1",
        help="loopback address to bind (127.0.0.1, ::1 or localhost; nothing else is accepted)",
    )
    parser.add_argument(
        "--no-browser", action="store_true", help="do not open the page in the default browser"
    )
    parser.add_argument(
        "--timeout",
        type=positive_float,
        default=60.0,
        metavar="S",
        help="seconds a build may take before it is stopped (default 60)",
    )
    parser.add_argument(
        "--memory-limit",
        type=positive_float,
        default=None,
        metavar="MB",
        help="memory a build may use before it fails with MemoryError (default: half of RAM)",
    )
    parser.add_argument(
        "--poll", action="store_true", help="poll file times instead of using watchfiles"
    )
    parser.add_argument(
        "--html",
        metavar="OUT.html",
        help="write one self-contained HTML page of the model instead of serving",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``dqcad view``; returns the exit status (the server runs until interrupted).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options: model, assignments, host, port, browser, timeout, poll, html.

    Returns
    -------
    int
        0 after Ctrl-C stops the server, or once the ``--html`` page is written.

    Raises
    ------
    UsageError
        A bad model path, port, host (only loopback addresses) or HTML destination.
    """
    model_path = check_model_path(args.model)
    if args.html:
        return _write_html(args, model_path)
    if not 0 <= args.port <= 65535:
        raise UsageError(f"expected a port in 0..65535, got {args.port}")
    from dqcad.errors import InputError
    from dqcad.viewer.server import ViewerServer, check_loopback

    try:
        check_loopback(args.host)
    except InputError as exc:
        raise UsageError(str(exc)) from None
    try:
        server = ViewerServer(
            model_path,
            args.assignments,
            host=args.host,
            port=args.port,
            timeout=args.timeout,
            polling=True if args.poll else None,
            memory_limit="default" if args.memory_limit is None else int(args.memory_limit * 2**20),
        )
    except OSError as exc:
        reason = exc.strerror or exc
        raise UsageError(f"cannot listen on {args.host}:{args.port}: {reason}") from None
    server.start()
    say = (lambda text: None) if args.quiet else (lambda text: print(text, file=sys.stderr))
    say(f"dqcad view: serving {model_path} at {server.url} (Ctrl-C to stop)")
    if not args.no_browser:
        import webbrowser

        webbrowser.open(server.url)
    try:
        seq = -1
        while True:
            snap = server.wait_for(lambda s, last=seq: s["seq"] != last, timeout=3600)
            seq = snap["seq"]
            if snap["status"] == "ready":
                say(
                    f"built {model_path.name}: {snap['triangles']:,} triangles "
                    f"in {snap['buildTime']:.2f} s (version {snap['version']})"
                )
            elif snap["status"] == "error" and snap["error"]:
                say(f"build failed: {snap['error']['error']}")
    except TimeoutError:
        pass
    except KeyboardInterrupt:
        say("dqcad view: stopped")
    finally:
        server.close()
    return EXIT_OK


def _write_html(args: argparse.Namespace, model_path) -> int:  # type: ignore[no-untyped-def]
    from dqcad.viewer import write_html
    from dqcad.viewer.worker import build_model

    check_output_dir(args.html)
    started = time.perf_counter()
    model, _, parts = build_model(str(model_path), {}, args.assignments)
    target = write_html(parts, args.html, model.name + ".py")
    if not args.quiet:
        size = target.stat().st_size / 1e6
        print(
            f"wrote {target} ({size:.1f} MB) in {time.perf_counter() - started:.2f} s",
            file=sys.stderr,
        )
    return EXIT_OK
