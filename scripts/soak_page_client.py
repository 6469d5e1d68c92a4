#!/usr/bin/env python3
"""A live-page client for the soak (scripts/soak.sh): every 2 s it opens the run's WebSocket (with the page's
token and Origin, as the browser does), reads frames for half a second and drops the connection without a
close handshake. Stops after SECONDS, or once the run is gone; prints how many connections got a frame.

    soak_page_client.py PAGE_URL SECONDS
"""
import base64
import os
import socket
import sys
import time
from urllib.parse import urlparse


def connect_once(url):
    u = urlparse(url)
    path = "/ws?" + u.query
    with socket.create_connection((u.hostname, u.port), timeout=5) as s:
        key = base64.b64encode(os.urandom(16)).decode()
        s.sendall((f"GET {path} HTTP/1.1\r\nHost: {u.hostname}:{u.port}\r\nUpgrade: websocket\r\n"
                   f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
                   f"Origin: http://{u.hostname}:{u.port}\r\n\r\n").encode())
        data = b""
        while b"\r\n\r\n" not in data:
            chunk = s.recv(4096)
            if not chunk:
                return False
            data += chunk
        if not data.startswith(b"HTTP/1.1 101"):
            raise RuntimeError("handshake refused: " + data.split(b"\r\n")[0].decode())
        rest = data.split(b"\r\n\r\n", 1)[1]
        end = time.time() + 0.5
        s.settimeout(0.5)
        while time.time() < end and len(rest) < 2:
            try:
                chunk = s.recv(65536)
            except socket.timeout:
                break
            if not chunk:
                break
            rest += chunk
        return len(rest) >= 2  # at least one frame's header arrived


def main():
    url, seconds = sys.argv[1], float(sys.argv[2])
    stop = time.time() + seconds
    tried = got = 0
    while time.time() < stop:
        tried += 1
        try:
            if connect_once(url):
                got += 1
        except (ConnectionRefusedError, ConnectionResetError):
            tried -= 1
            break  # the run has ended
        time.sleep(2.0)
    print(f"page client: {got} of {tried} connections got a frame")
    if tried == 0 or got < tried:
        sys.exit(1)


if __name__ == "__main__":
    main()
