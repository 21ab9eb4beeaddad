"""Off loopback only with --allow-remote; Zenoh's TLS and user/password from a config file: the right
credentials play, wrong or missing ones are refused with a clear error (a certificate made in the test);
the example router's access control (configs/zenoh/router-acl.json5) lets players play and nothing else."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time

import pytest
from live_testlib import ROOT, free_port, running_server, server_log

from playclient import Session, SessionError


def _openssl(*args: str, cwd) -> None:
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True, timeout=60)


@pytest.fixture(scope="module")
def tls_files(tmp_path_factory):
    """A test CA, a server certificate it signs for localhost, a user dictionary and three client configs."""
    if shutil.which("openssl") is None:
        pytest.skip("the openssl command is not installed (apt-get install openssl)")
    d = tmp_path_factory.mktemp("tls")
    _openssl(
        "req",
        "-x509",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        "ca.key",
        "-out",
        "ca.pem",
        "-days",
        "2",
        "-subj",
        "/CN=playroom test CA",
        cwd=d,
    )
    _openssl(
        "req",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        "server.key",
        "-out",
        "server.csr",
        "-subj",
        "/CN=localhost",
        cwd=d,
    )
    (d / "san.cnf").write_text("subjectAltName=DNS:localhost,IP:127.0.0.1\n")
    _openssl(
        "x509",
        "-req",
        "-in",
        "server.csr",
        "-CA",
        "ca.pem",
        "-CAkey",
        "ca.key",
        "-CAcreateserial",
        "-out",
        "server.pem",
        "-days",
        "2",
        "-extfile",
        "san.cnf",
        cwd=d,
    )
    (d / "users.txt").write_text("alice:right-password\n")
    server = {
        "transport": {
            "link": {
                "tls": {
                    "listen_certificate": str(d / "server.pem"),
                    "listen_private_key": str(d / "server.key"),
                }
            },
            "auth": {"usrpwd": {"dictionary_file": str(d / "users.txt")}},
        }
    }
    (d / "server.json5").write_text(json.dumps(server))

    def client(name, auth):
        config = {"transport": {"link": {"tls": {"root_ca_certificate": str(d / "ca.pem")}}}}
        if auth:
            config["transport"]["auth"] = {"usrpwd": auth}
        (d / name).write_text(json.dumps(config))
        return str(d / name)

    return {
        "ca": str(d / "ca.pem"),
        "server_cert": str(d / "server.pem"),
        "server_key": str(d / "server.key"),
        "server": str(d / "server.json5"),
        "right": client("right.json5", {"user": "alice", "password": "right-password"}),
        "wrong": client("wrong.json5", {"user": "alice", "password": "guess"}),
        "none": client("none.json5", None),
    }


def test_listening_off_loopback_needs_allow_remote(tmp_path):
    command = [sys.executable, "-m", "playroom_cli.main", "serve", "--listen", f"tcp/0.0.0.0:{free_port()}"]
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "--allow-remote" in result.stderr, result.stderr


def test_tls_with_user_password_admits_the_right_credentials_only(tmp_path, tls_files):
    endpoint = f"tls/localhost:{free_port()}"
    extra = ("--zenoh-config", tls_files["server"])
    with running_server(tmp_path, *extra, endpoint=endpoint) as (process, endpoint):
        with Session.connect(endpoint, seed=3, timeout=60.0, config_file=tls_files["right"]) as s:
            s.wait_for(lambda st: st.step >= 2, timeout=20)
            reply = s.say("lift the robot")
            heard = s.wait_for(lambda st: st.heard.get("solver") == "lift the robot", timeout=10)
            assert heard.step - reply.step == 1
        for config in ("wrong", "none"):
            with pytest.raises(SessionError, match="refused the connection"):
                Session.connect(endpoint, timeout=60.0, config_file=tls_files[config])
        # The terminal client says the same and exits 1 (no hang until its 60 s connect timeout).
        command = [
            sys.executable,
            "-m",
            "playroom_cli.main",
            "play",
            "--connect",
            endpoint,
            "--viewer",
            "none",
        ]
        command += ["--zenoh-config", tls_files["wrong"]]
        result = subprocess.run(
            command, cwd=ROOT, capture_output=True, text=True, timeout=55, stdin=subprocess.DEVNULL
        )
        assert result.returncode == 1 and "refused the connection" in result.stderr, result.stderr
        assert process.poll() is None, server_log(tmp_path)


def test_servers_and_clients_meet_through_a_router(tmp_path):
    """A Zenoh router (zenoh's own, in router mode, as `zenohd` runs it) between two servers and a client."""
    import zenoh

    router_endpoint = f"tcp/127.0.0.1:{free_port()}"
    config = zenoh.Config()
    config.insert_json5("mode", '"router"')
    config.insert_json5("listen/endpoints", json.dumps([router_endpoint]))
    config.insert_json5("scouting/multicast/enabled", "false")
    router = zenoh.open(config)
    try:
        via = ("--connect", router_endpoint)
        with (
            running_server(tmp_path / "a", *via, server_id="alpha"),
            running_server(tmp_path / "b", *via, server_id="beta") as (process, _),
        ):
            with Session.connect(router_endpoint, server_id="beta", seed=3, timeout=60.0) as s:
                assert s.session_id.startswith("beta-")
                s.wait_for(lambda st: st.step >= 2, timeout=20)
                reply = s.say("go to the door")
                heard = s.wait_for(lambda st: st.heard.get("solver") == "go to the door", timeout=10)
                assert heard.step - reply.step == 1
            with pytest.raises(SessionError, match="no server 'gamma' answered"):
                Session.connect(router_endpoint, server_id="gamma", timeout=3.0)
            assert process.poll() is None, server_log(tmp_path / "b")
    finally:
        router.close()


ACL_EXAMPLE = ROOT / "configs" / "zenoh" / "router-acl.json5"


def _acl_router(tls_files, endpoint: str, users: str):
    """Returns the example access-control router (docs/networking.md), its files and endpoint replaced."""
    import zenoh

    config = zenoh.Config.from_file(str(ACL_EXAMPLE))  # the example itself, as `zenohd -c` reads it
    tls = {
        "listen_certificate": tls_files["server_cert"],
        "listen_private_key": tls_files["server_key"],
    }
    config.insert_json5("transport/link/tls", json.dumps(tls))
    config.insert_json5("transport/auth/usrpwd/dictionary_file", json.dumps(users))
    config.insert_json5("listen/endpoints", json.dumps([endpoint]))
    return zenoh.open(config)


def test_the_example_access_control_lets_players_play_and_nothing_more(tmp_path, tls_files):
    """A player may open a session, play it and watch others; it may not answer requests (and read their
    session keys), publish fake episode ends, or pose as a server."""
    import zenoh

    from playclient.session import client_config
    from recordings import live, protocol

    users = tmp_path / "users.txt"
    users.write_text("gpu1:server-password\nalice:alice-password\nbob:bob-password\n")

    def user_config(name: str, password: str) -> str:
        path = tmp_path / f"{name}.json5"
        tls = {"root_ca_certificate": tls_files["ca"]}
        auth = {"usrpwd": {"user": name, "password": password}}
        path.write_text(json.dumps({"transport": {"link": {"tls": tls}, "auth": auth}}))
        return str(path)

    router_endpoint = f"tls/localhost:{free_port()}"
    router = _acl_router(tls_files, router_endpoint, str(users))
    try:
        via = ("--connect", router_endpoint, "--zenoh-config", user_config("gpu1", "server-password"))
        with running_server(tmp_path / "srv", *via, server_id="gpu1") as (process, _):
            bob = zenoh.open(client_config(router_endpoint, user_config("bob", "bob-password")))
            asked: list[str] = []
            watched: list[bytes] = []
            try:
                keep = [
                    bob.declare_queryable("playroom/**", lambda query: asked.append(str(query.key_expr))),
                    bob.liveliness().declare_token(live.KEY_SERVER_ALIVE.format(server="fake")),
                ]
                alice = user_config("alice", "alice-password")
                connect = {"server_id": "gpu1", "seed": 3, "timeout": 60.0, "config_file": alice}
                with Session.connect(router_endpoint, **connect) as s:
                    keep.append(
                        bob.declare_subscriber(
                            live.KEY_VIEWER.format(session=s.session_id),
                            lambda sample: watched.append(sample.payload.to_bytes()),
                        )
                    )
                    s.wait_for(lambda st: st.step >= 2, timeout=20)
                    fake_end = protocol.EpisodeEnd(episode_id=0, num_steps=1, reason="success", verdict=True)
                    bob.put(protocol.KEY_EPISODE_END.format(session=s.session_id), protocol.encode(fake_end))
                    reply = s.say("lift the robot")
                    heard = s.wait_for(lambda st: st.heard.get("solver") == "lift the robot", timeout=10)
                    assert heard.step - reply.step == 1
                    servers = s._z.liveliness().get(live.KEY_SERVER_ALIVE.format(server="*"), timeout=2.0)
                    found = sorted(str(r.ok.key_expr).rsplit("/", 1)[-1] for r in servers if r.ok is not None)
                    assert found == ["gpu1"]
                    time.sleep(0.5)
                    assert s.episodes_ended == []  # bob's fake episode end never arrived
                assert asked == []  # no request (and no session key) reached bob's queryable
                assert watched  # watching is allowed: any player may subscribe to any session
            finally:
                bob.close()
            assert process.poll() is None, server_log(tmp_path / "srv")
    finally:
        router.close()
