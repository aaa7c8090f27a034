"""The tour guide of a CoBot (paper §5): topic by topic, stop by stop, sharing
participants with the other guides. Plain Python; the ROS node wraps ``TourGuideApp``."""
from mrtm.tour.context import KbContext
from mrtm.tour.guide import TourGuideApp
from mrtm.tour.settings import GuideSettings

__all__ = ["KbContext", "GuideSettings", "TourGuideApp"]
