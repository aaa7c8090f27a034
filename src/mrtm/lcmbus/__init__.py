"""The LCM edge: the team bus and a robot's local bus over LCM (``LcmTransport``), Tank's
MRTM (``lcm_mrtm``), its apps' client and behaviour servers (``local``), and Tank's speech."""
