"""A free port taken by another XML-RPC server before roscore binds it (a roslaunch or a
node of a parallel test): the roscore comes up on another one."""
import threading
from xmlrpc.server import SimpleXMLRPCServer

from mrtm.launch.ros import Roscore


def test_a_roscore_whose_port_was_taken_first_comes_up_on_another(tmp_path, isolated):
    core = Roscore(tmp_path / "core")
    squatter = SimpleXMLRPCServer(("127.0.0.1", core.port), logRequests=False)
    threading.Thread(target=squatter.serve_forever, daemon=True).start()
    taken = core.port
    try:
        assert not core.online()               # something answers there, not a master
        core.start()
        assert core.port != taken and core.online()
        assert core.env["ROS_MASTER_URI"].endswith(f":{core.port}")
    finally:
        core.stop()
        squatter.shutdown()
        squatter.server_close()
