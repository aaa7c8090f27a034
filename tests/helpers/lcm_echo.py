"""An LCM peer process for the tests: answers each Directory.people2office request
on ECHO_REQ with a reply on ECHO_REP whose office is the name reversed."""
import sys

import lcm

from mrtm_lcm import directory_people2office_rep_t, directory_people2office_req_t


def main():
    bus = lcm.LCM(sys.argv[1])

    def on_request(channel, data):
        req = directory_people2office_req_t.decode(data)
        rep = directory_people2office_rep_t()
        rep.header.id = req.header.id
        rep.header.robot = "echo"
        rep.office = req.personName[::-1]
        bus.publish("ECHO_REP", rep.encode())

    bus.subscribe("ECHO_REQ", on_request)
    print("ready", flush=True)
    while True:
        bus.handle_timeout(1000)


if __name__ == "__main__":
    main()
