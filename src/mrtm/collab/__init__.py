"""Robot Collaboration (paper §5.3): matching participants to guides and exchanging them.

Pure Python: no ROS, no LCM. The tour guide node owns a :class:`Guide` (and its
:class:`Roster`), feeds it the messages of the team bus and calls ``tick()``.
"""
from mrtm.collab.matching import STRATEGIES, GuideView, benefit, choose_transfers, gains
from mrtm.collab.messages import (GIVE, TAKE, Accept, Ack, Beat, Commit, Context,
                                  ContextRequest, Give, Message, Refuse, Take)
from mrtm.collab.protocol import ContextProvider, Guide, GuideConfig, owner_of
from mrtm.collab.roster import GIVEN, HELD, Record, Roster

__all__ = ["Accept", "Ack", "Beat", "Commit", "Context", "ContextProvider", "ContextRequest",
           "GIVE", "GIVEN", "Give", "Guide", "GuideConfig", "GuideView", "HELD", "Message",
           "Record", "Refuse", "Roster", "STRATEGIES", "TAKE", "Take", "benefit",
           "choose_transfers", "gains", "owner_of"]
