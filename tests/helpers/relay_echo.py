"""A TCP echo server in this process's network namespace, relayed to its parent's loopback
(mrtm.launch.hostrelay); prints ``echo PORT relayed URL`` and runs until stdin closes.

    relay_echo.py HOST_PORT [IDLE_S MAX_CONNECTIONS]
"""
import socket
import sys
import threading

from mrtm.launch.hostrelay import relay_to_parent


def serve(listener):
    while True:
        conn, _ = listener.accept()
        threading.Thread(target=echo, args=(conn,), daemon=True).start()


def echo(conn):
    with conn:
        while data := conn.recv(65536):
            conn.sendall(data)


def main():
    listener = socket.create_server(("127.0.0.1", 0))
    threading.Thread(target=serve, args=(listener,), daemon=True).start()
    port = listener.getsockname()[1]
    limits = {"idle_s": float(sys.argv[2]), "max_connections": int(sys.argv[3])} \
        if len(sys.argv) > 3 else {}
    url, relay = relay_to_parent(f"http://127.0.0.1:{port}/", int(sys.argv[1]), **limits)
    print(f"echo {port} relayed {url if relay else '-'}", flush=True)
    sys.stdin.read()
    if relay:
        relay.close()


if __name__ == "__main__":
    main()
