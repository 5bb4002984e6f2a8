#!/usr/bin/env python3
"""docs/server.md against the real server (ctest label `docs`; needs the native and web builds):

1. the options tables list exactly the options of `hooke-server --help`, with the same defaults;
2. every `build/server/hooke-server ...` command line of the document runs as written from a
   folder laid out like the repository root (build/, build-wasm/, lessons/ linked in, data/ fresh),
   with only --port/--ws-port set to 0 and --host kept on 127.0.0.1: GET / is the index.html of
   the web root it names (or the default one), /api/lessons lists its lessons folder, the start-up
   log names both, --data-dir gets scenes.db, /api/config reports the documented limit defaults;
3. a binary with no install prefix and no build tree around it stops with an error naming
   --lessons-dir; with --lessons-dir but no site it serves the API and GET / names --web-root;
4. the unit and /etc/default blocks of the document are the packaged files.
Usage: server_docs_test.py SOURCE_DIR BUILD_DIR WASM_BUILD_DIR"""
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import Failure, Server, check, get  # noqa: E402


def code_blocks(md):
    return re.findall(r"^```[a-z]*\n(.*?)^```", md, re.S | re.M)


def command_lines(block, program):
    """Lines of a code block starting with `program`, `\\` continuations joined."""
    joined = re.sub(r"\\\n\s*", " ", block)
    return [l.strip() for l in joined.splitlines() if l.strip().startswith(program)]


def help_defaults(help_text):
    """{option: default} from --help: '(default X...)' or the limits' '--opt N (X)'."""
    out = {}
    for m in re.finditer(r"^\s+(--[a-z-]+)(?: [A-Z]+)?\s+.*?(?:\(default:? ([^;),]+)|$)", help_text, re.M):
        out[m.group(1)] = (m.group(2) or "").strip()
    for m in re.finditer(r"(--[a-z-]+) [A-Z]+ \(([^)]+)\)", help_text):
        out[m.group(1)] = m.group(2).strip()
    return out


def doc_options(md):
    """{option: default cell} of the two options tables."""
    out = {}
    for m in re.finditer(r"^\| `(--[a-z-]+)(?: [A-Z]+)?` \| ([^|]*) \|", md, re.M):
        out[m.group(1)] = m.group(2).strip()
    return out


def lesson_ids(folder):
    return sorted(d for d in os.listdir(folder) if os.path.isfile(os.path.join(folder, d, "scene.json")))


def main():
    src, build, wasm_build = (os.path.abspath(a) for a in sys.argv[1:4])
    server_bin = os.path.join(build, "server", "hooke-server")
    md = open(os.path.join(src, "docs", "server.md")).read()
    help_text = subprocess.run([server_bin, "--help"], stdout=subprocess.PIPE, text=True, check=True).stdout
    tmp = tempfile.mkdtemp(prefix="hooke-docs-")
    try:
        # 1. options and defaults
        helped, documented = help_defaults(help_text), doc_options(md)
        check(set(helped) == set(documented),
              f"options in --help but not in docs/server.md: {sorted(set(helped) - set(documented))}; "
              f"in docs/server.md but not in --help: {sorted(set(documented) - set(helped))}")
        for opt, default in helped.items():
            doc = documented[opt].replace("`", "").split()
            doc_first = doc[0].rstrip(",") if doc else ""
            if default:
                check(doc_first == default.split()[0],
                      f"{opt}: docs/server.md says default {documented[opt]!r}, --help says {default!r}")
            else:
                check(doc_first in ("none", "off"), f"{opt}: no default in --help, docs/server.md says {documented[opt]!r}")
        print(f"{len(helped)} options, the same in --help and docs/server.md, defaults agree")

        # 2. every documented command line, from a folder laid out like the repository root
        lines = [l for b in code_blocks(md) for l in command_lines(b, "build/server/hooke-server")]
        check(len(lines) >= 3, f"docs/server.md has the documented command lines ({len(lines)} found)")
        limit_defaults = {o[2:].replace("-", "_"): documented[o] for o in documented if o.startswith("--max-")}
        for n, line in enumerate(lines):
            root = os.path.join(tmp, f"root{n}")
            os.makedirs(root)
            os.symlink(build, os.path.join(root, "build"))
            os.symlink(wasm_build, os.path.join(root, "build-wasm"))
            os.symlink(os.path.join(src, "lessons"), os.path.join(root, "lessons"))
            words = shlex.split(line)
            given = {words[i]: words[i + 1] for i in range(1, len(words) - 1) if words[i].startswith("--")}
            for opt in given:
                check(opt in helped, f"`{line}`: {opt} is not an option of hooke-server")
            for opt in ("--web-root", "--lessons-dir"):
                if opt in given:
                    check(os.path.isdir(os.path.join(root, given[opt])), f"`{line}`: {opt} {given[opt]} does not exist")
            argv = words + ["--port", "0", "--ws-port", "0"]
            if given.get("--host", "127.0.0.1") != "127.0.0.1":
                argv += ["--host", "127.0.0.1"]  # tests never listen beyond loopback
            web_root = os.path.realpath(os.path.join(root, given.get("--web-root", "build-wasm/site")))
            lessons = os.path.realpath(os.path.join(root, given.get("--lessons-dir", "lessons")))
            data = os.path.join(root, given.get("--data-dir", "data"))
            with Server(argv, cwd=root) as srv:
                check(srv.host == "127.0.0.1", f"`{line}`: listens on {srv.host}")
                status, ctype, body = get(srv.base + "/")
                check(status == 200 and body == open(os.path.join(web_root, "index.html"), "rb").read(),
                      f"`{line}`: GET / is {web_root}/index.html (got {status})")
                status, _, body = get(srv.base + "/api/lessons")
                ids = sorted(l["id"] for l in json.loads(body))  # served in course order
                check(status == 200 and ids == lesson_ids(lessons), f"`{line}`: /api/lessons {ids}")
                status, _, body = get(srv.base + "/api/config")
                limits = json.loads(body)["limits"]
                for key, doc in limit_defaults.items():
                    if key in limits and f"--{key.replace('_', '-')}" not in given:
                        check(float(doc) == float(limits[key]), f"/api/config {key} {limits[key]}, documented {doc}")
                check(os.path.isfile(os.path.join(data, "scenes.db")), f"`{line}`: {data}/scenes.db")
                rc = srv.stop()
            check(rc == 0, f"`{line}`: exit status {rc} after SIGTERM")
            log = srv.stderr
            m = re.search(r" lessons=(\S+) web=(\S+) ", log)
            # the log shows the paths as given (relative ones to the server's folder, root)
            logged = [os.path.realpath(os.path.join(root, p)) for p in m.groups()] if m else []
            check(logged == [lessons, web_root],
                  f"`{line}`: start-up log names lessons {lessons} and web {web_root}:\n{log}")
            print(f"ok: {line}")

        # 3. no install prefix, no build tree: errors that name the option
        lone = os.path.join(tmp, "lone", "bin")
        os.makedirs(lone)
        shutil.copy2(server_bin, lone)
        p = subprocess.run([os.path.join(lone, "hooke-server"), "--port", "0", "--ws-port", "0", "--data-dir",
                            os.path.join(tmp, "lone", "data")], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, timeout=30, cwd=tmp)
        check(p.returncode == 2 and "set --lessons-dir DIR" in p.stderr and "share/hooke/lessons" in p.stderr,
              f"no lessons: exit 2 naming --lessons-dir and where it looked (got {p.returncode}: {p.stderr!r})")
        print("no lessons found:", p.stderr.strip())
        p = subprocess.run([server_bin, "--port", "0", "--lessons-dir", os.path.join(tmp, "nowhere")],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=30, cwd=tmp)
        check(p.returncode == 2 and "--lessons-dir: not a folder" in p.stderr, f"bad --lessons-dir: {p.stderr!r}")
        with Server([os.path.join(lone, "hooke-server"), "--port", "0", "--ws-port", "0", "--lessons-dir",
                     os.path.join(src, "lessons"), "--data-dir", os.path.join(tmp, "lone", "data")], cwd=tmp) as srv:
            status, _, body = get(srv.base + "/")
            check(status == 404 and b"--web-root" in body, f"no site: GET / -> {status} {body!r}")
            status, _, body = get(srv.base + "/api/lessons")
            check(status == 200 and len(json.loads(body)) == len(lesson_ids(os.path.join(src, "lessons"))),
                  "no site: the API still serves the lessons")
            srv.stop()
        check("no web site found" in srv.stderr and "--web-root DIR" in srv.stderr,
              f"no site: the log names --web-root:\n{srv.stderr}")
        print("no site found: API only, GET / 404 naming --web-root")

        # 4. the packaged files, as documented
        blocks = code_blocks(md)
        for rel in ("packaging/hooke-server.service", "packaging/hooke-server.default"):
            text = open(os.path.join(src, rel)).read()
            check(text in blocks, f"docs/server.md shows {rel} as it is")
        print("the unit and its configuration in docs/server.md are the packaged files")
        return 0
    except Failure as e:
        print(f"FAILED: {e}")
        return 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
