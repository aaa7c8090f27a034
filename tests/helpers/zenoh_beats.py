"""A robot stand-in on a Zenoh team bus: publishes a beat every 0.1 s and ``BULK`` bytes a
second of filler (a guide's statuses and exchanges), and prints each beat it hears as a
JSON line ``{"from": NAME, "at": MONOTONIC}``.  Usage: zenoh_beats.py NAME URL BULK"""
import json
import sys
import threading
import time

from mrtm.zenohbus.transport import ZenohTransport

PERIOD_S = 0.1


def main():
    name, url, bulk = sys.argv[1], sys.argv[2], int(sys.argv[3])
    bus = ZenohTransport(url)
    out = threading.Lock()

    def heard(channel, data):
        line = json.dumps({"from": channel.split(".", 1)[1], "at": time.monotonic()})
        with out:
            print(line, flush=True)
    bus.subscribe(r"BEAT\..*", heard)
    bus.subscribe(r"BULK\..*", lambda channel, data: None)
    print("ready", flush=True)
    while True:
        bus.publish(f"BEAT.{name}", b"x" * 100)
        bus.publish(f"BULK.{name}", b"y" * int(bulk * PERIOD_S))
        time.sleep(PERIOD_S)


if __name__ == "__main__":
    main()
