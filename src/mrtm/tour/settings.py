"""A tour guide's settings: one frozen, validated value with one set of defaults, read by
the guide (``TourGuideApp``), its exchange (``GuideConfig``) and its ROS node (from the
node's private parameters, :meth:`GuideSettings.from_params`)."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Callable

from mrtm.collab.matching import strategy
from mrtm.collab.messages import GIVE, TAKE
from mrtm.collab.protocol import GuideConfig
from mrtm.core.errors import BadArguments, ConfigError

__all__ = ["GuideSettings", "EXCHANGE_ON"]

#: When a guide starts an exchange: with a guide on its floor, at the tour's start, both, never.
EXCHANGE_ON = ("proximity", "start", "both", "never")


@dataclass(frozen=True)
class GuideSettings:
    """How a guide matches, exchanges and keeps visitors' data."""
    # what the exchange reads has the exchange's defaults (GuideConfig), written once
    strategy: str = GuideConfig.strategy    # a registered one (mrtm.collab.STRATEGIES)
    exchange_on: str = "proximity"      # one of EXCHANGE_ON
    mode: str = TAKE                    # take (B, §5.3.2) or give (A, §5.3.1)
    detail_threshold: float = GuideConfig.detail_threshold   # share that hears details
    transfer_cost: float = GuideConfig.transfer_cost     # benefit a transfer must beat
    keep_one: bool = GuideConfig.keep_one   # a taker never empties the owner's group
    retention_s: float = 3600.0         # a visitor's data kept after their tour here ended
    #: what a returning visitor heard (not who they are) kept after last heard: 90 days
    return_retention_s: float = 90 * 24 * 3600.0
    settle_in: bool = GuideConfig.settle_in  # one handed over stays till they heard more

    def __post_init__(self):
        try:
            strategy(self.strategy)
        except BadArguments as exc:
            raise ConfigError(f"strategy: {exc}") from None
        if self.exchange_on not in EXCHANGE_ON:
            raise ConfigError(f"exchange_on {self.exchange_on!r}: one of {', '.join(EXCHANGE_ON)}")
        if self.mode not in (GIVE, TAKE):
            raise ConfigError(f"mode {self.mode!r}: give or take")
        if not 0.0 <= self.detail_threshold <= 1.0:
            raise ConfigError(f"detail_threshold {self.detail_threshold!r}: a share in [0, 1]")
        if not (math.isfinite(self.transfer_cost) and self.transfer_cost >= 0):
            raise ConfigError(f"transfer_cost {self.transfer_cost!r}: not negative")
        for name in ("retention_s", "return_retention_s"):
            if not getattr(self, name) >= 0:
                raise ConfigError(f"{name} {getattr(self, name)!r}: seconds, not negative")

    @classmethod
    def from_params(cls, get: Callable[[str, Any], Any]) -> "GuideSettings":
        """From parameters named as the fields, ``get(name, default)`` (``rospy.get_param``
        on ``~name``): each converted to the field's type, a ConfigError naming the one
        that cannot be."""
        values = {}
        for f in fields(cls):
            default = getattr(cls, f.name)
            raw = get(f.name, default)
            kind = type(default)
            if kind is bool and not isinstance(raw, bool):
                raise ConfigError(f"parameter {f.name}: true or false, not {raw!r}")
            try:
                values[f.name] = kind(raw)
            except (TypeError, ValueError):
                raise ConfigError(f"parameter {f.name}: a {kind.__name__}, not {raw!r}") from None
        return cls(**values)

    def exchange_config(self) -> GuideConfig:
        """The exchange protocol's settings from these (its timing at its defaults)."""
        return GuideConfig(strategy=self.strategy, transfer_cost=self.transfer_cost,
                           keep_one=self.keep_one, detail_threshold=self.detail_threshold,
                           settle_in=self.settle_in)
