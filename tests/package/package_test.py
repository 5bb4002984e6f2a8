#!/usr/bin/env python3
"""The Debian package, end to end (ctest label `package`; needs root, the web build, dpkg and apt):

1. scripts/package.sh --no-build builds hooke_VERSION_ARCH.deb from the built trees;
2. dpkg-deb --info / --contents: name, version, architecture, Depends (every library the binaries
   link, by its Debian package, plus adduser), the conffile, the maintainer scripts, the files
   (binaries, every file of the site, every lesson, unit, configuration, man pages);
3. apt-get install ./hooke_*.deb: the user hooke, /var/lib/hooke owned by it, the unit enabled,
   systemd-analyze verify on the installed unit;
4. /usr/bin/hooke-server started as the unit's ExecStart would run it (its User, Group,
   WorkingDirectory, EnvironmentFile) with only host and ports moved to free ones on 127.0.0.1:
   GET / is the packaged index.html, /api/lessons the packaged lessons, a .wasm file is served as
   application/wasm; SIGTERM stops it with status 0; /usr/bin/hooke runs a packaged lesson;
5. apt-get remove keeps /var/lib/hooke and the configuration; dpkg --purge deletes them, the user
   and the unit's enablement.

The machine is left as it was: the package is purged at the end even when a check fails. A hooke
package installed by someone else (no marker of this test) is never touched: the test is skipped.
Usage: package_test.py SOURCE_DIR BUILD_DIR WASM_BUILD_DIR"""
import fcntl
import grp
import json
import os
import pwd
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import Failure, Server, check, get  # noqa: E402

SKIP = 77
MARKER = "/var/tmp/hooke-package-test.installed"
APT_ENV = dict(os.environ, DEBIAN_FRONTEND="noninteractive")


def run(argv, timeout=300, check_rc=True, **kw):
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout, text=True, **kw)
    if check_rc and p.returncode != 0:
        raise Failure(f"{' '.join(argv)} exited {p.returncode}:\n{p.stdout}")
    return p.stdout


def dpkg_status(pkg):
    p = subprocess.run(["dpkg-query", "-W", "-f=${Status}", pkg], stdout=subprocess.PIPE,
                       stderr=subprocess.DEVNULL, text=True)
    return p.stdout.strip() if p.returncode == 0 else ""


def installed(pkg="hooke"):
    st = dpkg_status(pkg)
    return st != "" and not st.endswith("not-installed") and "config-files" not in st


def known_to_dpkg(pkg="hooke"):
    st = dpkg_status(pkg)
    return st != "" and not st.endswith("not-installed")


def purge():
    """dpkg --purge hooke (also a half-installed one); the marker goes with it."""
    if known_to_dpkg():
        run(["dpkg", "--purge", "--force-remove-reinstreq", "hooke"], timeout=120, check_rc=False, env=APT_ENV)
    if not known_to_dpkg() and os.path.exists(MARKER):
        os.remove(MARKER)


def library_packages(binaries):
    """The Debian package of every shared library the binaries need (readelf NEEDED -> ldd path ->
    dpkg -S), the independent expectation for Depends."""
    pkgs = {}
    for b in binaries:
        needed = re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", run(["readelf", "-d", b]))
        paths = dict(re.findall(r"^\s*(\S+) => (\S+)", run(["ldd", b]), re.M))
        for soname in needed:
            path = paths.get(soname)
            check(path and os.path.exists(path), f"{b}: ldd does not resolve {soname}")
            real = os.path.realpath(path)
            owner = None
            for cand in (path, real, real.replace("/usr/lib/", "/lib/", 1), path.replace("/lib/", "/usr/lib/", 1)):
                p = subprocess.run(["dpkg", "-S", cand], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
                if p.returncode == 0:
                    owner = p.stdout.split(":")[0].strip()
                    break
            check(owner, f"no Debian package owns {path} ({soname}, needed by {b})")
            pkgs[soname] = owner
    return pkgs


def unit_fields(text):
    fields = {}
    for line in text.splitlines():
        m = re.match(r"^(\w+)=(.*)$", line)
        if m:
            fields.setdefault(m.group(1), m.group(2))
    return fields


def main():
    src, build, wasm_build = (os.path.abspath(a) for a in sys.argv[1:4])
    if os.geteuid() != 0:
        print("SKIP: installs a package system-wide; run as root (CI runs as root on a throw-away machine)")
        return SKIP
    for tool in ("dpkg-deb", "apt-get", "readelf", "ldd", "setpriv"):
        if shutil.which(tool) is None:
            print(f"SKIP: {tool} is missing")
            return SKIP

    # One run at a time on a machine: lock this script itself (nothing new is left behind).
    lock = open(os.path.abspath(__file__), "rb")
    fcntl.flock(lock, fcntl.LOCK_EX)
    if known_to_dpkg():
        if not os.path.exists(MARKER):
            print("SKIP: a hooke package is installed on this machine, not by this test: not touching it")
            return SKIP
        print("an earlier run of this test left hooke installed: purging it first")
        purge()
        check(not known_to_dpkg(), "could not purge the hooke left by an earlier run")
    check(not os.path.exists("/usr/bin/hooke-server"), "/usr/bin/hooke-server exists but no package owns it")
    check(not os.path.exists("/var/lib/hooke"), "/var/lib/hooke exists before the package is installed")
    user_before = any(u.pw_name == "hooke" for u in pwd.getpwall())
    check(not user_before, "a user hooke exists before the package is installed")

    tmp = tempfile.mkdtemp(prefix="hooke-package-")
    server = None
    t0 = time.monotonic()
    try:
        # 1. build
        out = run(["bash", os.path.join(src, "scripts/package.sh"), "--no-build", "--out", tmp], timeout=300,
                  env=dict(os.environ, HOOKE_BUILD=build, HOOKE_WASM_BUILD=wasm_build))
        deb = out.strip().splitlines()[-1]
        arch = run(["dpkg", "--print-architecture"]).strip()
        version = re.search(r"project\(hooke VERSION ([0-9.]+)", open(os.path.join(src, "CMakeLists.txt")).read()).group(1)
        check(os.path.basename(deb) == f"hooke_{version}_{arch}.deb", f"package file name {deb}")
        print(f"built {os.path.basename(deb)} ({os.path.getsize(deb)} bytes) in {time.monotonic() - t0:.1f} s")

        # 2. inspect
        info = run(["dpkg-deb", "--info", deb])
        field = lambda name: run(["dpkg-deb", "-f", deb, name]).strip()  # noqa: E731
        check(field("Package") == "hooke", "Package: hooke")
        check(field("Version") == version, f"Version: {version}")
        check(field("Architecture") == arch, f"Architecture: {arch}")
        depends = [d.strip() for d in field("Depends").split(",")]
        dep_names = {re.split(r"[ (]", d)[0] for d in depends}
        libs = library_packages([os.path.join(build, "hooke"), os.path.join(build, "server/hooke-server")])
        for soname, pkg in sorted(libs.items()):
            check(pkg in dep_names, f"Depends names {pkg} (it provides {soname}); Depends: {field('Depends')}")
        check("adduser" in dep_names, "Depends names adduser (postinst creates the user with it)")
        for must in ("libsqlite3-0", "libstdc++6", "libc6"):
            check(must in dep_names, f"Depends names {must}")
        print("Depends:", field("Depends"))
        for script in ("postinst", "prerm", "postrm", "conffiles", "control"):
            check(re.search(rf"^\s+\d+ bytes,\s+\d+ lines\s+\*?\s*{script}\b", info, re.M), f"control member {script}")
        conffiles = run(["bash", "-c", f"dpkg-deb --ctrl-tarfile {shlex.quote(deb)} | tar -xO ./conffiles"])
        check(conffiles.split() == ["/etc/default/hooke-server"], f"conffiles: {conffiles!r}")

        contents = run(["dpkg-deb", "--contents", deb])
        files = {}
        for line in contents.splitlines():
            parts = line.split(None, 5)
            path = parts[5].split(" -> ")[0]
            files[path.lstrip(".")] = parts[0]
        for f in ("/usr/bin/hooke", "/usr/bin/hooke-server", "/lib/systemd/system/hooke-server.service",
                  "/etc/default/hooke-server", "/usr/share/man/man1/hooke.1.gz",
                  "/usr/share/man/man1/hooke-server.1.gz", "/usr/share/doc/hooke/server.md",
                  "/usr/share/doc/hooke/copyright"):
            check(f in files, f"the package has {f}")
        for f in ("/usr/bin/hooke", "/usr/bin/hooke-server"):
            check(files[f] == "-rwxr-xr-x", f"{f} is executable ({files[f]})")
        site = os.path.join(wasm_build, "site")
        site_files = sorted(os.path.relpath(os.path.join(d, n), site) for d, _, ns in os.walk(site) for n in ns)
        for rel in site_files:
            check(f"/usr/share/hooke/site/{rel}" in files, f"the package has the site's {rel}")
        wasm = [rel for rel in site_files if rel.endswith(".wasm")]
        check(wasm, "the site has a .wasm file")
        lessons = sorted(d for d in os.listdir(os.path.join(src, "lessons"))
                         if os.path.isfile(os.path.join(src, "lessons", d, "scene.json")))
        check(len(lessons) >= 1, "the source tree has lessons")
        for lesson in lessons:
            for name in os.listdir(os.path.join(src, "lessons", lesson)):
                check(f"/usr/share/hooke/lessons/{lesson}/{name}" in files, f"the package has lesson {lesson}/{name}")
        print(f"contents: {len(files)} entries, {len(site_files)} site files, {len(lessons)} lessons")

        # 3. install
        open(MARKER, "w").write(deb + "\n")
        run(["apt-get", "install", "-y", "-o", "DPkg::Lock::Timeout=120", deb], timeout=300, env=APT_ENV)
        check(installed(), f"hooke installed (dpkg status {dpkg_status('hooke')!r})")
        user = pwd.getpwnam("hooke")
        check(user.pw_uid < 1000, f"hooke is a system user (uid {user.pw_uid})")
        check(grp.getgrgid(user.pw_gid).gr_name == "hooke", "hooke's primary group is hooke")
        st = os.stat("/var/lib/hooke")
        check(st.st_uid == user.pw_uid and st.st_gid == user.pw_gid, "/var/lib/hooke owned by hooke:hooke")
        check(oct(st.st_mode & 0o777) == "0o750", f"/var/lib/hooke mode {oct(st.st_mode & 0o777)}")
        check(os.path.islink("/etc/systemd/system/multi-user.target.wants/hooke-server.service"),
              "the unit is enabled (multi-user.target.wants link)")
        if shutil.which("systemd-analyze"):
            # It also opens the unit's Documentation= man page, where man is installed.
            man = [] if shutil.which("man") else ["--man=no"]
            p = subprocess.run(["systemd-analyze", "verify"] + man + ["/lib/systemd/system/hooke-server.service"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
            # Without systemd as PID 1 it may only complain about the missing system manager.
            problems = [l for l in p.stdout.splitlines() if "hooke-server" in l]
            check(not problems, f"systemd-analyze verify hooke-server.service:\n{p.stdout}")
            print("systemd-analyze verify: no complaint about hooke-server.service")
        else:
            print("systemd-analyze not installed: unit not verified")

        # 4. run as the unit's ExecStart would
        unit = unit_fields(open("/lib/systemd/system/hooke-server.service").read())
        check(unit.get("User") == "hooke" and unit.get("Group") == "hooke", "the unit runs as hooke:hooke")
        env_file = unit.get("EnvironmentFile", "").lstrip("-")
        check(env_file == "/etc/default/hooke-server", f"EnvironmentFile {env_file}")
        opts = run(["bash", "-c", f"set -a; . {env_file}; printf %s \"$HOOKE_SERVER_OPTS\""]).split()
        check("--data-dir" in opts and opts[opts.index("--data-dir") + 1] == "/var/lib/hooke",
              f"the packaged configuration keeps data in /var/lib/hooke: {opts}")
        exec_start = unit["ExecStart"].split()
        check(exec_start == ["/usr/bin/hooke-server", "$HOOKE_SERVER_OPTS"], f"ExecStart {unit['ExecStart']}")
        argv = [exec_start[0]] + opts + ["--host", "127.0.0.1", "--port", "0", "--ws-port", "0"]
        runas = ["setpriv", f"--reuid={user.pw_uid}", f"--regid={user.pw_gid}", "--init-groups", "--"]
        env = {"PATH": "/usr/bin:/bin", "LANG": "C.UTF-8"}
        server = Server(runas + argv, cwd=unit.get("WorkingDirectory", "/"), env=env)
        status, ctype, body = get(server.base + "/")
        check(status == 200 and "text/html" in ctype, f"GET / -> {status} {ctype}")
        check(body == open(os.path.join(site, "index.html"), "rb").read(), "GET / is the packaged index.html")
        status, ctype, body = get(server.base + "/api/lessons")
        check(status == 200, f"GET /api/lessons -> {status}")
        ids = sorted(l["id"] for l in json.loads(body))  # served in course order
        check(ids == lessons, f"/api/lessons lists the packaged lessons: {ids} vs {lessons}")
        status, ctype, body = get(f"{server.base}/{wasm[0]}")
        check(status == 200 and ctype.startswith("application/wasm"), f"GET /{wasm[0]} -> {status} {ctype}")
        check(body[:4] == b"\0asm" and body == open(os.path.join(site, wasm[0]), "rb").read(),
              f"/{wasm[0]} is the packaged wasm module")
        check(os.stat("/var/lib/hooke/scenes.db").st_uid == user.pw_uid, "scenes.db written by hooke in /var/lib/hooke")
        rc = server.stop()
        check(rc == 0, f"SIGTERM: hooke-server exit status {rc}\n{server.stderr}")
        check("lessons=/usr/share/hooke/lessons" in server.stderr and "web=/usr/share/hooke/site" in server.stderr,
              f"the server found the packaged site and lessons next to /usr/bin:\n{server.stderr}")
        print(f"served /, /api/lessons ({len(ids)} lessons), /{wasm[0]} as user hooke; clean SIGTERM")
        first = os.path.join("/usr/share/hooke/lessons", lessons[0], "scene.json")
        out = run(["/usr/bin/hooke", "info", first, "--json"], cwd="/", env=env)
        check(json.loads(out)["particles"] > 0, f"/usr/bin/hooke info {first}")
        out = run(["/usr/bin/hooke", "lessons", "--only", lessons[0]], cwd="/", env=env, timeout=300)
        check(lessons[0] in out, f"/usr/bin/hooke lessons --only {lessons[0]} finds the packaged lessons:\n{out}")
        for name in ("hooke", "hooke-server"):
            page = run(["bash", "-c", f"zcat /usr/share/man/man1/{name}.1.gz"])
            help_text = run([f"/usr/bin/{name}", "--help"], env=env)
            for opt in sorted(set(re.findall(r"--[a-z][a-z-]+", help_text))):
                check(opt.replace("-", r"\-") in page or opt in page, f"man {name} mentions {opt}")
        print("man pages carry every option of --help")

        # 5. remove, then purge
        run(["apt-get", "remove", "-y", "-o", "DPkg::Lock::Timeout=120", "hooke"], timeout=300, env=APT_ENV)
        check(not installed() and known_to_dpkg(), f"removed, configuration kept ({dpkg_status('hooke')!r})")
        check(not os.path.exists("/usr/bin/hooke-server") and not os.path.exists("/usr/share/hooke"),
              "remove deletes the program files")
        check(os.path.exists("/var/lib/hooke/scenes.db"), "remove keeps /var/lib/hooke")
        check(os.path.exists("/etc/default/hooke-server"), "remove keeps the conffile /etc/default/hooke-server")
        run(["dpkg", "--purge", "hooke"], timeout=120, env=APT_ENV)
        check(not known_to_dpkg(), "purged")
        for gone in ("/var/lib/hooke", "/etc/default/hooke-server", "/etc/systemd/system/hooke-server.service",
                     "/etc/systemd/system/multi-user.target.wants/hooke-server.service"):
            check(not os.path.lexists(gone), f"purge deletes {gone}")
        check(not any(u.pw_name == "hooke" for u in pwd.getpwall()), "purge deletes the user hooke")
        check(not any(g.gr_name == "hooke" for g in grp.getgrall()), "purge deletes the group hooke")
        leftovers = [f for f in os.listdir("/var/lib/systemd/deb-systemd-helper-enabled")
                     if "hooke" in f] if os.path.isdir("/var/lib/systemd/deb-systemd-helper-enabled") else []
        check(not leftovers, f"purge forgets the unit's enablement state: {leftovers}")
        print(f"remove kept the data, purge deleted it; {time.monotonic() - t0:.1f} s in all")
        return 0
    except Failure as e:
        print(f"FAILED: {e}")
        return 1
    finally:
        if server is not None and server.proc.poll() is None:
            server.stop()
        purge()
        shutil.rmtree(tmp, ignore_errors=True)


def on_term(signum, frame):
    raise SystemExit(f"signal {signum}: cleaning up")


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGINT, on_term)
    sys.exit(main())
