"""The supervising level (section 5): the loop of operations that executes a plan.

Idle until a plan arrives. Then, per cell: 'change orientation' (encoders reset first) runs
the cell's action; 'exit from current cell' drives until a border is detected (encoders
reset at the border); 'entrance to adjacent cell' drives ne pulses to the next centre and,
once more than half the body is in, asks the host for plan updates. The loop ends with a
'change orientation': on action 4 (stop) or after the plan's last action; the robot then
waits idle for the host. A plan from the host replaces the rest of the current one; its
first action goes to the next 'change orientation' (this cell's, if its turn has not counted
a pulse yet). A front reading below the stop threshold during linear
displacement stops the robot until a human resumes it.

Distances are the mean of both wheels' pulses, kept as the sum (left + right) compared with
twice the target: integer arithmetic, no division. The mean is what the body centre
travels; a single wheel over- or under-counts while Table 4 steers (50 against 120 duty).

The counts that end a motion are enforced by the main loop, between ticks: a spot turn's
command carries each wheel's ne as an encoder total, and an entrance that ends in a turn
or a stop carries the sum (``MotorCommand.stop_*_at``). The tick then sees the count
reached and moves on. With ``localization.border_at=midpoint`` the reset at a border is
placed halfway between the readings that saw its first and its second post.

Everything here is integers and fixed-size: the state is ``mb_state_t`` of the firmware's
control core (``firmware/core/mb_supervisor.c``), which follows this module line by line;
the events are codes with integer arguments (``robot.events``), at most MAX_EVENTS a tick.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from mazebot_lab.frozen import maker
from mazebot_lab.link.messages import (
    FINISH_REASONS,
    FinishReason,
    HostMessage,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    RobotMessage,
    Stopped,
)
from mazebot_lab.robot.actions import Action, Decision
from mazebot_lab.robot.events import (
    IN_CELL_ENTERED,
    IN_NEXT_CELL,
    IN_THIS_CELL,
    STARTS_HERE,
    ControllerEvent,
    EventCode,
)
from mazebot_lab.robot.executive import Executive
from mazebot_lab.robot.frames import NO_LIMIT, STOP, ControlFrame, MotorCommand
from mazebot_lab.robot.localization import BOTH_POSTS, POST_LEFT, POST_RIGHT, BorderDetector
from mazebot_lab.robot.operation import Operation
from mazebot_lab.robot.params import ControllerParams
from mazebot_lab.robot.plan import PLAN_CAPACITY, PlanBuffer

MAX_EVENTS = 8  # events kept per tick (mb_output_t.events); more are dropped
MAX_OUTBOX = 4  # messages sent per tick (mb_output_t.outbox); a tick sends at most 3


@dataclass(slots=True)
class ControllerState:
    """All the controller remembers between ticks (``mb_state_t``: a fixed, small struct)."""

    operation: Operation = Operation.IDLE
    plan_id: int = 0
    plan: PlanBuffer = field(default_factory=PlanBuffer)
    # The plan's cell the robot is in (from the border on: the cell being entered). -1 after a
    # plan replaced the rest mid-turn or during the exit: that plan starts in the next cell.
    action_index: int = 0
    turn_action: int = 0  # the action 'change orientation' is executing
    turn_seen: tuple[int, int] = (0, 0)  # pulses since the reset at the previous tick
    settle_ticks: int = 0  # ticks waited for the wheels to stop, before or after the turn
    quiet_ticks: int = 0  # consecutive ticks without a new pulse
    turn_started: bool = False  # the spot turn itself has begun (the robot stood still)
    reset_left: int = 0  # encoder totals at the last reset
    reset_right: int = 0
    exit_start_sum: int = 0  # left + right pulses since the reset when the exit began
    posts_seen: int = 0  # border detection: posts seen during the current y dip (bits)
    first_post_left: int = 0  # encoder totals at the reading that saw this dip's first post
    first_post_right: int = 0
    left_post_sum: int = 0  # left + right totals at the reading that first saw the left post
    right_post_sum: int = 0  # ... the right post (both valid while posts_seen has its bit)
    correction_ticks: int = 0  # heading correction still to drive: > 0 TL ticks, < 0 TR
    plan_requested: bool = False  # a plan request went out for the cell being entered
    resume_operation: Operation = Operation.IDLE  # what a Resume returns to after a front stop

    def copy(self) -> ControllerState:
        return replace(self, plan=self.plan.copy())


@dataclass(frozen=True, slots=True)
class TickOutput:
    """What one control tick produces."""

    command: MotorCommand
    outbox: tuple[RobotMessage, ...]
    operation: str  # an Operation value
    action_index: int
    action_code: int | None
    decision: str | None  # KD/TL/TR during linear displacement, else None
    enc_left_since_reset: int
    enc_right_since_reset: int
    events: tuple[ControllerEvent, ...]


# TickOutput(*fields), every field in order, without its generated __init__ (mazebot_lab.frozen)
_new_tick_output = maker(TickOutput)

_LINEAR = (Operation.EXIT_CELL, Operation.ENTER_CELL)


class Supervisor:
    """The state machine; deterministic: the same frames and messages give the same outputs."""

    def __init__(self, params: ControllerParams) -> None:
        self._executive = Executive(params)
        self._detector = BorderDetector(params)
        self._entrance_sum = 2 * params.entrance_pulses
        self._request_sum = 2 * params.plan_request_pulses
        self._settle_ticks = params.turn_settle_ticks
        self._quiet_ticks = params.turn_settle_quiet_ticks
        self._correction_q8 = params.correction_q8
        self._max_correction = params.max_correction_ticks
        self._state = ControllerState()
        self._events: list[ControllerEvent] = []
        self._outbox: list[RobotMessage] = []

    @property
    def state(self) -> ControllerState:
        """A copy of the current state."""
        return self._state.copy()

    def step(self, frame: ControlFrame, inbox: Sequence[HostMessage]) -> TickOutput:
        """One control tick: messages first, then the current operation on ``frame``."""
        self._events.clear()
        self._outbox.clear()
        for message in inbox:
            self._receive(message, frame)
        command, decision = self._run(frame)
        s = self._state
        return _new_tick_output(
            command,
            tuple(self._outbox),
            s.operation.value,
            s.action_index,
            self._action_code(),
            None if decision is None else decision.value,  # decision
            frame.enc_left - s.reset_left,  # enc_left_since_reset
            frame.enc_right - s.reset_right,  # enc_right_since_reset
            tuple(self._events),
        )

    def _emit(self, code: EventCode, *args: int) -> None:
        if len(self._events) < MAX_EVENTS:
            self._events.append(ControllerEvent(code, args))

    def _send(self, message: RobotMessage) -> None:
        if len(self._outbox) < MAX_OUTBOX:
            self._outbox.append(message)

    # ------------------------------------------------------------------ link messages

    def _receive(self, message: HostMessage, frame: ControlFrame) -> None:
        s = self._state
        if isinstance(message, Plan):
            self._adopt(message, frame)
        elif isinstance(message, Resume):
            if s.operation is Operation.STOPPED:
                s.operation = s.resume_operation
                self._emit(EventCode.RESUMED, s.operation.code)
        elif isinstance(message, NoChange):
            pass  # the plan stands; nothing to do

    def _adopt(self, plan: Plan, frame: ControlFrame) -> None:
        s = self._state
        if not s.plan.load(plan.actions):
            self._emit(EventCode.PLAN_REJECTED, plan.plan_id, len(plan.actions), PLAN_CAPACITY)
            return
        s.plan_id = plan.plan_id
        if s.operation in (Operation.IDLE, Operation.STOPPED):
            # A reactivation by the host: the loop opens here with 'change orientation'.
            s.action_index = 0
            self._emit(EventCode.PLAN_RECEIVED, plan.plan_id, STARTS_HERE)
            self._begin_change_orientation(frame)
            return
        turn_not_started = s.operation is Operation.CHANGE_ORIENTATION and (
            frame.enc_left == s.reset_left and frame.enc_right == s.reset_right
        )
        if turn_not_started:
            # No wheel has counted a pulse of this cell's turn: the new plan's turn replaces it.
            s.action_index = 0
            s.turn_action = s.plan[0]
            where = IN_THIS_CELL
        elif s.operation is Operation.ENTER_CELL:
            s.action_index = 0
            where = IN_CELL_ENTERED
        else:
            # Mid-turn or leaving the cell: this cell's action goes on, the plan starts next.
            s.action_index = -1
            where = IN_NEXT_CELL
        self._emit(EventCode.PLAN_RECEIVED, plan.plan_id, where)

    # ------------------------------------------------------------------ operations

    def _run(self, frame: ControlFrame) -> tuple[MotorCommand, Decision | None]:
        s = self._state
        left = frame.enc_left - s.reset_left
        right = frame.enc_right - s.reset_right
        if s.operation is Operation.CHANGE_ORIENTATION:
            # The motions run separately: before and after a spot turn the robot stands
            # until a tick brings no new pulse (its wheels stopped coasting).
            moving, s.turn_seen = (left, right) != s.turn_seen, (left, right)
            s.quiet_ticks = 0 if moving else s.quiet_ticks + 1
            if not s.turn_started:
                if self._settling():
                    return STOP, None
                self._reset(frame)  # the turn counts its pulses from standstill
                left = right = 0
                s.turn_seen, s.settle_ticks, s.quiet_ticks = (0, 0), 0, 0
                s.turn_started = True
            command, done = self._executive.spot_turn(s.turn_action, left, right)
            if not done:
                # The main loop cuts each wheel at its ne, between ticks (Table 2).
                ne_left, ne_right = self._executive.turn_pulses(s.turn_action)
                return command.limited(
                    s.reset_left + ne_left if ne_left else NO_LIMIT,
                    s.reset_right + ne_right if ne_right else NO_LIMIT,
                    command.stop_sum_at,
                ), None
            if self._settling():
                return STOP, None
            # At -1 a new plan replaced the rest of the old one and starts in the next cell.
            if s.action_index >= 0 and s.turn_action == Action.STOP:
                return self._finish("stop")
            if s.action_index >= 0 and s.action_index + 1 >= len(s.plan):
                return self._finish("actions_ran_out")
            s.operation = Operation.EXIT_CELL
            s.exit_start_sum = left + right
            s.posts_seen = 0
        if s.operation in _LINEAR and self._executive.front_blocked(frame):
            s.resume_operation, s.operation = s.operation, Operation.STOPPED
            self._send(Stopped("front_stop"))
            self._emit(EventCode.FRONT_STOP, frame.td_us[0], frame.td_us[1])
            return STOP, None
        if s.operation is Operation.EXIT_CELL and self._border(frame, left + right):
            self._reset(frame)
            if self._detector.at_midpoint:
                # A yawed robot sees its two posts apart: the middle of its front crossed
                # the border halfway between (integer halves, as the firmware counts).
                s.reset_left = (s.first_post_left + frame.enc_left) // 2
                s.reset_right = (s.first_post_right + frame.enc_right) // 2
            left, right = frame.enc_left - s.reset_left, frame.enc_right - s.reset_right
            s.action_index += 1
            s.plan_requested = False
            s.operation = Operation.ENTER_CELL
            _, y_uT, z_uT = frame.mag_uT
            _, _, td_left, td_right = frame.td_us
            self._emit(EventCode.BORDER_DETECTED, s.action_index, y_uT, z_uT, td_left, td_right)
            self._heading_from_posts()
        if s.operation is Operation.ENTER_CELL:
            if not s.plan_requested and left + right >= self._request_sum:
                s.plan_requested = True
                self._send(PlanRequest(s.plan_id, s.action_index))
                self._emit(EventCode.PLAN_REQUEST, s.plan_id, s.action_index)
            if left + right >= self._entrance_sum:
                self._begin_change_orientation(frame)
                # The new cell's turn starts this tick; a 'keep direction' falls through to
                # the exit at once. At most one more level: the encoders were just reset.
                return self._run(frame)
        if s.operation is Operation.ENTER_CELL:
            command, decision = self._linear(frame)
            if self._action_code() == Action.KEEP:
                return command, decision  # drives on through the centre into the next exit
            # The robot stops at the centre to turn: the main loop cuts both wheels at ne.
            limit = s.reset_left + s.reset_right + self._entrance_sum
            return command.limited(command.stop_left_at, command.stop_right_at, limit), decision
        if s.operation is Operation.EXIT_CELL:
            return self._linear(frame)
        return STOP, None  # idle or stopped

    def _linear(self, frame: ControlFrame) -> tuple[MotorCommand, Decision]:
        """Linear displacement: a pending heading correction first, else Tables 4 and 5."""
        s = self._state
        if s.correction_ticks:
            decision = Decision.TL if s.correction_ticks > 0 else Decision.TR
            s.correction_ticks -= 1 if s.correction_ticks > 0 else -1
            return self._executive.steer(decision), decision
        return self._executive.linear(frame)

    def _heading_from_posts(self) -> None:
        """At a border: the yaw the two posts' readings show, as TL/TR ticks to drive.

        A robot yawed to the right reaches its left post first: the left sensor leads by
        the gap (in mean pulses) between the two posts' readings, w * sin(yaw) for side
        sensors w apart. It turns left to square up, by the ticks that yaw takes.
        """
        s = self._state
        if not self._correction_q8 or s.posts_seen != BOTH_POSTS:
            return
        gap = s.right_post_sum - s.left_post_sum  # > 0: the left post came first
        ticks = min((abs(gap) * self._correction_q8 + 128) >> 8, self._max_correction)
        if ticks:
            s.correction_ticks = ticks if gap > 0 else -ticks
            self._emit(EventCode.HEADING_CORRECTION, gap, s.correction_ticks)

    def _settling(self) -> bool:
        """Stand while the wheels may still turn: until enough ticks brought no new pulse
        (one pulse is 13 degrees of a spot turn), at most the settle limit."""
        s = self._state
        if s.quiet_ticks >= self._quiet_ticks or s.settle_ticks >= self._settle_ticks:
            return False
        s.settle_ticks += 1
        return True

    def _border(self, frame: ControlFrame, pulse_sum: int) -> bool:
        s = self._state
        before = s.posts_seen
        found, s.posts_seen = self._detector.detect(
            frame, pulse_sum - s.exit_start_sum, s.posts_seen
        )
        if not before and s.posts_seen:  # this dip's first post
            s.first_post_left, s.first_post_right = frame.enc_left, frame.enc_right
        new_posts = s.posts_seen & ~before
        if new_posts & POST_LEFT:
            s.left_post_sum = frame.enc_left + frame.enc_right
        if new_posts & POST_RIGHT:
            s.right_post_sum = frame.enc_left + frame.enc_right
        return found

    def _begin_change_orientation(self, frame: ControlFrame) -> None:
        s = self._state
        self._reset(frame)
        s.turn_action = s.plan[s.action_index]
        s.correction_ticks = 0  # the turn ahead squares the robot to a new corridor
        # A turn waits for the robot to stand (-1: at least one tick); keep and stop do not.
        turning = any(self._executive.turn_pulses(s.turn_action))
        s.turn_seen, s.settle_ticks, s.quiet_ticks = (-1, -1), 0, 0
        s.turn_started = not turning
        s.operation = Operation.CHANGE_ORIENTATION

    def _reset(self, frame: ControlFrame) -> None:
        self._state.reset_left = frame.enc_left
        self._state.reset_right = frame.enc_right

    def _finish(self, reason: FinishReason) -> tuple[MotorCommand, None]:
        s = self._state
        s.operation = Operation.IDLE
        self._send(PlanFinished(s.plan_id, s.action_index, reason))
        self._emit(EventCode.PLAN_FINISHED, s.plan_id, s.action_index, FINISH_REASONS.index(reason))
        return STOP, None

    def _action_code(self) -> int | None:
        s = self._state
        if s.operation is Operation.CHANGE_ORIENTATION:
            return s.turn_action
        if 0 <= s.action_index < len(s.plan):
            return s.plan[s.action_index]
        return None
