"""The supervising level (section 5) driven through a straight corridor of cells.

The corridor is a kinematic stand-in, not the simulator: each tick a wheel with a non-zero
duty counts one pulse and moves the body by its direction; spot turns do not move it.
The side sensors (x = 4.0 cm ahead of the body centre) see posts and the landmark's y dip
around every border.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_tables import paper_run_config, paper_tables

from mazebot_lab.firmware.params import controller_params, plan_request_pulses, pulse_length_m
from mazebot_lab.geometry import CELL_M
from mazebot_lab.link.messages import (
    HostMessage,
    NoChange,
    Plan,
    PlanFinished,
    PlanRequest,
    Resume,
    Stopped,
)
from mazebot_lab.robot.controller import OnboardController
from mazebot_lab.robot.frames import NO_LIMIT, STOP, MotorCommand, SensorFrame
from mazebot_lab.robot.operation import Operation
from mazebot_lab.robot.supervisor import TickOutput

ROBOT = paper_run_config().robot
PULSE_M = pulse_length_m(ROBOT)
CFG_TABLES = paper_tables()
SENSOR_X_M = next(s.x_m for s in ROBOT.sensors if s.name == "side_left")
BODY_M = ROBOT.body_length_m


@dataclass
class Corridor:
    """A row of cells; ``centre_m`` is the body centre's distance from the first border."""

    centre_m: float = CELL_M / 2
    enc_left: int = 100  # totals since power-on: not zero, so resets show
    enc_right: int = 200
    tick: int = 0
    front_td_us: int = 500
    side_td_us: tuple[int, int] = (60, 60)
    z_spike_at_m: float | None = None  # metal in the maze: a z signal away from landmarks

    def frame(self) -> SensorFrame:
        sensor_m = self.centre_m + SENSOR_X_M
        to_border_m = abs(sensor_m - round(sensor_m / CELL_M) * CELL_M)
        side = (10, 12) if to_border_m <= 0.006 else self.side_td_us
        y_uT = -350.0 if to_border_m <= 0.010 else 20.0
        spike = self.z_spike_at_m is not None and abs(sensor_m - self.z_spike_at_m) <= 0.006
        return SensorFrame(
            t_s=self.tick * 0.05,
            td_us=(self.front_td_us, self.front_td_us, side[0], side[1]),
            mag_uT=(0.0, y_uT, 400.0 if spike else -45.0),
            enc_left=self.enc_left,
            enc_right=self.enc_right,
        )

    def drive(self, command: MotorCommand) -> None:
        left = (1 if command.dir_left else -1) if command.duty_left else 0
        right = (1 if command.dir_right else -1) if command.duty_right else 0
        self.enc_left += abs(left)
        self.enc_right += abs(right)
        if left == right:  # both forward, both backward, or both stopped
            self.centre_m += left * PULSE_M
        self.tick += 1


def controller(
    strategy: str = "y_and_posts", settle_ticks: int = 0, quiet_ticks: int = 1
) -> OnboardController:
    """The paper's controller; by default with the loop's operations back to back (no wait
    for the wheels to stop around a spot turn), so tick counts read off the tables."""
    localization = dataclasses.replace(paper_run_config().localization, strategy=strategy)
    tables = dataclasses.replace(
        paper_tables(), turn_settle_ticks=settle_ticks, turn_settle_quiet_ticks=quiet_ticks
    )
    return OnboardController(controller_params(tables, localization, ROBOT))


def run(
    robot: OnboardController,
    corridor: Corridor,
    ticks: int,
    inbox: Mapping[int, Sequence[HostMessage]] | None = None,
    react: Callable[[TickOutput], Sequence[HostMessage]] | None = None,
) -> list[TickOutput]:
    """Step the controller ``ticks`` times; ``inbox`` by tick, ``react`` answers an output."""
    inbox = dict(inbox or {})
    outputs: list[TickOutput] = []
    for tick in range(ticks):
        out = robot.step(corridor.frame(), inbox.get(tick, ()))
        outputs.append(out)
        corridor.drive(out.command)
        if react is not None:
            inbox[tick + 1] = [*inbox.get(tick + 1, ()), *react(out)]
    return outputs


def unlimited(command: MotorCommand) -> MotorCommand:
    """The command's duties and directions, without its pulse limits."""
    return dataclasses.replace(
        command, stop_left_at=NO_LIMIT, stop_right_at=NO_LIMIT, stop_sum_at=NO_LIMIT
    )


def operations(outputs: Sequence[TickOutput]) -> list[str]:
    """The operations in order, repeats collapsed."""
    ops: list[str] = []
    for out in outputs:
        if not ops or ops[-1] != out.operation:
            ops.append(out.operation)
    return ops


def messages(outputs: Sequence[TickOutput]) -> list[object]:
    return [m for out in outputs for m in out.outbox]


def events(outputs: Sequence[TickOutput], kind: str) -> list[int]:
    """The ticks with an event of ``kind``."""
    return [i for i, out in enumerate(outputs) if any(e.type == kind for e in out.events)]


def test_idle_until_a_plan_arrives() -> None:
    outputs = run(controller(), Corridor(), 5)
    assert {out.operation for out in outputs} == {"idle"}
    assert {out.command for out in outputs} == {STOP}
    assert messages(outputs) == []


def test_the_loop_opens_with_change_orientation_after_an_encoder_reset() -> None:
    out = run(controller(), Corridor(), 1, {0: [Plan(1, (1, 4))]})[0]
    assert (out.operation, out.action_index, out.action_code) == ("change_orientation", 0, 1)
    assert (out.enc_left_since_reset, out.enc_right_since_reset) == (0, 0)
    # turn left: left back, right forward
    assert unlimited(out.command) == MotorCommand(90, 90, 0, 1)


def test_turns_and_entrances_that_end_in_a_turn_carry_the_main_loops_pulse_limits() -> None:
    corridor = Corridor()
    corridor.enc_left, corridor.enc_right = 100, 200  # totals since power-on
    outputs = run(controller(), corridor, 60, {0: [Plan(1, (1, 0, 2, 4))]})
    turn = outputs[0].command  # Table 2's ne counted from the reset, as totals
    assert (turn.stop_left_at, turn.stop_right_at, turn.stop_sum_at) == (106, 206, NO_LIMIT)
    entrances = [out for out in outputs if out.operation == "enter_cell"]
    into_keep = [out.command for out in entrances if out.action_code == 0]
    into_turn = [out.command for out in entrances if out.action_code == 2]
    assert into_keep and all(not c.has_limits for c in into_keep)  # drives on through
    # One target for the whole entrance: the totals at the border plus 2 x ne = 15 pulses.
    assert into_turn and len({c.stop_sum_at for c in into_turn}) == 1
    assert into_turn[0].stop_sum_at >= 300 + 2 * 15
    exits = [out.command for out in outputs if out.operation == "exit_cell"]
    assert exits and all(not c.has_limits for c in exits)  # the border ends the exit


def test_two_cells_straight_then_stop_runs_the_three_operations_per_cell() -> None:
    corridor = Corridor()
    outputs = run(controller(), corridor, 80, {0: [Plan(3, (0, 0, 4))]})
    assert operations(outputs) == ["exit_cell", "enter_cell", "exit_cell", "enter_cell", "idle"]
    # 'keep direction' turns by nothing, so its 'change orientation' takes no tick of its own.
    assert len(events(outputs, "border_detected")) == 2
    assert messages(outputs)[-1] == PlanFinished(3, 2, "stop")
    # The robot ends near the centre of the third cell (the 15 pulses overshoot it a little).
    assert corridor.centre_m == pytest.approx(2.5 * CELL_M, abs=0.03)
    assert {out.decision for out in outputs if out.operation in ("exit_cell", "enter_cell")} == {
        "KD"
    }
    assert {out.decision for out in outputs if out.operation == "idle"} == {None}


def test_the_encoders_are_reset_before_the_change_of_orientation_and_at_the_border() -> None:
    outputs = run(controller(), Corridor(), 80, {0: [Plan(1, (2, 0, 4))]})
    borders = events(outputs, "border_detected")
    assert borders
    for tick in borders:
        assert (outputs[tick].enc_left_since_reset, outputs[tick].enc_right_since_reset) == (0, 0)
        assert outputs[tick - 1].enc_left_since_reset > 0
    turns = [i for i, out in enumerate(outputs) if out.operation == "change_orientation"]
    assert turns[0] == 0 and outputs[0].enc_left_since_reset == 0
    # After turning right (6 pulses per wheel) the exit goes on counting from that reset.
    first_exit = next(i for i, out in enumerate(outputs) if out.operation == "exit_cell")
    assert outputs[first_exit].enc_left_since_reset == 6


def test_a_plan_request_is_sent_once_when_more_than_half_the_body_is_in_the_new_cell() -> None:
    # Detection at the side sensors (at the body's face), which may still be 1.6 cm
    # (controller.detection_lead_m) short of the border line: L/2 - x - 1.6 = -1.6 cm of the
    # body is in then. After a reset at the border n counted pulses guarantee n - 1 pulses
    # of travel: 9 counted guarantee 8.07 cm more, 6.47 cm > 5.5 cm; 8 counted only 5.46 cm.
    lead_m = CFG_TABLES.detection_lead_m
    n = plan_request_pulses(ROBOT, 0.5, lead_m)
    assert n == 9
    inside_m = BODY_M / 2 - SENSOR_X_M - lead_m
    assert inside_m + (n - 2) * PULSE_M < BODY_M / 2 < inside_m + (n - 1) * PULSE_M
    outputs = run(controller(), Corridor(), 80, {0: [Plan(5, (0, 0, 4))]})
    requests = [m for m in messages(outputs) if isinstance(m, PlanRequest)]
    assert requests == [PlanRequest(5, 1), PlanRequest(5, 2)]  # one per cell entered
    for tick in events(outputs, "plan_request"):
        assert outputs[tick].operation == "enter_cell"
        assert outputs[tick].enc_left_since_reset == n


def test_no_change_keeps_the_plan() -> None:
    def no_change(out: TickOutput) -> Sequence[HostMessage]:
        return [NoChange(7) for m in out.outbox if isinstance(m, PlanRequest)]

    with_answer = run(controller(), Corridor(), 80, {0: [Plan(7, (0, 0, 4))]}, react=no_change)
    without = run(controller(), Corridor(), 80, {0: [Plan(7, (0, 0, 4))]})
    assert with_answer == without


def test_a_new_plan_replaces_the_rest_from_the_cell_being_entered() -> None:
    def replan(out: TickOutput) -> Sequence[HostMessage]:
        # The target changed: the host answers the first request with turn back, then stop.
        return [
            Plan(2, (3, 4)) for m in out.outbox if isinstance(m, PlanRequest) and m.plan_id == 1
        ]

    outputs = run(controller(), Corridor(), 80, {0: [Plan(1, (0, 0, 0, 4))]}, react=replan)
    turns = [out for out in outputs if out.operation == "change_orientation"]
    assert [(out.action_index, out.action_code) for out in turns] == [(0, 3)] * 13
    assert unlimited(turns[0].command) == MotorCommand(90, 90, 0, 1)
    # One more cell (the corridor does not model the heading), and the new plan's 4 ends it.
    assert messages(outputs)[-1] == PlanFinished(2, 1, "stop")
    assert len(events(outputs, "border_detected")) == 2


def test_a_plan_arriving_during_the_exit_starts_in_the_next_cell() -> None:
    outputs = run(controller(), Corridor(), 80, {0: [Plan(1, (0, 0, 0, 4))], 2: [Plan(9, (4,))]})
    assert outputs[2].action_index == -1 and outputs[2].action_code is None
    assert messages(outputs)[-1] == PlanFinished(9, 0, "stop")
    assert len(events(outputs, "border_detected")) == 1


def test_a_plan_arriving_before_the_turn_has_counted_a_pulse_replaces_this_cells_action() -> None:
    out = run(controller(), Corridor(), 1, {0: [Plan(1, (4,)), Plan(2, (1, 4))]})[0]
    assert (out.operation, out.action_index, out.action_code) == ("change_orientation", 0, 1)
    assert out.outbox == ()


def test_a_plan_arriving_mid_turn_lets_the_turn_finish_and_starts_in_the_next_cell() -> None:
    outputs = run(controller(), Corridor(), 60, {0: [Plan(1, (1, 4))], 3: [Plan(2, (4,))]})
    turns = [out.action_code for out in outputs if out.operation == "change_orientation"]
    assert turns == [1] * 6  # the left turn completes its 6 pulses
    assert len(events(outputs, "border_detected")) == 1
    assert messages(outputs)[-1] == PlanFinished(2, 0, "stop")


def test_action_4_ends_the_loop_and_the_robot_waits_idle() -> None:
    corridor = Corridor()
    outputs = run(controller(), corridor, 40, {0: [Plan(4, (0, 4, 0, 0))]})
    finished = events(outputs, "plan_finished")
    assert len(finished) == 1
    assert messages(outputs)[-1] == PlanFinished(4, 1, "stop")
    after = outputs[finished[0] :]
    assert {(out.operation, out.command) for out in after} == {("idle", STOP)}
    assert len(events(outputs, "border_detected")) == 1
    assert corridor.centre_m == pytest.approx(1.5 * CELL_M, abs=0.03)


def test_the_loop_ends_when_the_actions_run_out() -> None:
    outputs = run(controller(), Corridor(), 40, {0: [Plan(6, (0, 1))]})
    assert messages(outputs)[-1] == PlanFinished(6, 1, "actions_ran_out")
    assert outputs[-1].operation == "idle"
    # the last action is carried out (a turn left), then the loop ends
    assert [out.action_code for out in outputs if out.operation == "change_orientation"] == [1] * 6


def test_a_front_reading_below_60_us_stops_the_robot_until_resumed() -> None:
    robot, corridor = controller(), Corridor()
    start = run(robot, corridor, 3, {0: [Plan(1, (0, 0, 4))]})
    assert start[-1].operation == "exit_cell"
    corridor.front_td_us = 59
    stopped = run(robot, corridor, 5)
    assert {(out.operation, out.command) for out in stopped} == {("stopped", STOP)}
    assert messages(stopped) == [Stopped("front_stop")]  # once, not every tick
    position = corridor.centre_m
    corridor.front_td_us = 60  # a human removed the obstacle
    waiting = run(robot, corridor, 3)
    assert {out.operation for out in waiting} == {"stopped"}
    assert corridor.centre_m == position
    resumed = run(robot, corridor, 60, {0: [Resume()]})
    assert resumed[0].operation == "exit_cell"
    assert resumed[0].command == MotorCommand(90, 90, 1, 1)
    assert messages(resumed)[-1] == PlanFinished(1, 2, "stop")


def test_the_front_stop_is_not_checked_while_turning_on_the_spot() -> None:
    corridor = Corridor(front_td_us=30)  # facing a partition at close range
    outputs = run(controller(), corridor, 6, {0: [Plan(1, (1, 4))]})
    assert {out.operation for out in outputs} == {"change_orientation"}


def test_side_sensors_steer_the_linear_displacement() -> None:
    corridor = Corridor(side_td_us=(20, 100))  # close to the left partition
    outputs = run(controller(), corridor, 3, {0: [Plan(1, (0, 4))]})
    assert [(out.decision, out.command.duty_left, out.command.duty_right) for out in outputs] == [
        ("TR", 120, 50)
    ] * 3


def test_y_and_z_takes_a_z_spike_mid_cell_for_a_border() -> None:
    spike_m = CELL_M / 2 + SENSOR_X_M + 2 * PULSE_M  # two pulses into the exit, no landmark
    paper = run(controller(), Corridor(z_spike_at_m=spike_m), 6, {0: [Plan(1, (0, 0, 4))]})
    old = run(controller("y_and_z"), Corridor(z_spike_at_m=spike_m), 6, {0: [Plan(1, (0, 0, 4))]})
    assert events(paper, "border_detected") == [4]  # at the posts, 9.2 - 5.2 = 4.0 cm on
    assert events(old, "border_detected") == [2]  # the false border


def test_same_inputs_give_the_same_outputs() -> None:
    script = {0: [Plan(1, (2, 0, 1, 3, 4))]}
    first = run(controller(), Corridor(), 150, script)
    second = run(controller(), Corridor(), 150, script)
    assert first == second
    assert messages(first)[-1] == PlanFinished(1, 4, "stop")


def test_the_state_is_a_copy_to_inspect() -> None:
    robot = controller()
    run(robot, Corridor(), 1, {0: [Plan(1, (1, 4))]})
    state = robot.state
    assert state.operation is Operation.CHANGE_ORIENTATION
    assert (state.reset_left, state.reset_right) == (100, 200)
    state.operation = Operation.IDLE
    assert robot.state.operation is Operation.CHANGE_ORIENTATION


def test_a_new_plan_after_a_front_stop_restarts_the_loop_where_the_robot_is() -> None:
    robot, corridor = controller(), Corridor()
    run(robot, corridor, 3, {0: [Plan(1, (0, 0, 4))]})
    corridor.front_td_us = 40
    assert run(robot, corridor, 1)[0].operation == "stopped"
    corridor.front_td_us = 500
    out = run(robot, corridor, 1, {0: [Plan(2, (2, 4))]})[0]
    assert (out.operation, out.action_index, out.action_code) == ("change_orientation", 0, 2)
    assert (out.enc_left_since_reset, out.enc_right_since_reset) == (0, 0)


frames = st.builds(
    lambda td, mag, steps: (td, mag, steps),
    st.tuples(*[st.integers(0, 2500)] * 4),
    st.tuples(*[st.floats(-800, 800)] * 3),
    st.tuples(st.integers(0, 3), st.integers(0, 3)),
)
host_messages = st.lists(
    st.one_of(
        st.builds(Plan, st.integers(0, 9), st.lists(st.integers(0, 4), min_size=1).map(tuple)),
        st.builds(NoChange, st.integers(0, 9)),
        st.just(Resume()),
    ),
    max_size=2,
)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(frames, host_messages), max_size=120))
def test_any_frames_and_messages_keep_the_state_machine_consistent(
    script: list[
        tuple[tuple[tuple[int, ...], tuple[float, ...], tuple[int, int]], list[HostMessage]]
    ],
) -> None:
    robot = controller()
    enc_left = enc_right = 0
    requests_since_border = 0
    for (td, mag, (step_left, step_right)), inbox in script:
        enc_left, enc_right = enc_left + step_left, enc_right + step_right
        frame = SensorFrame(
            0.0, (td[0], td[1], td[2], td[3]), (mag[0], mag[1], mag[2]), enc_left, enc_right
        )
        out = robot.step(frame, inbox)
        assert out.operation in {op.value for op in Operation}
        assert 0 <= out.command.duty_left <= 255 and 0 <= out.command.duty_right <= 255
        linear = out.operation in ("exit_cell", "enter_cell")
        assert (out.decision is not None) == linear
        if out.operation in ("idle", "stopped"):
            assert out.command == STOP
        if any(e.type == "border_detected" for e in out.events):
            requests_since_border = 0
        requests_since_border += sum(isinstance(m, PlanRequest) for m in out.outbox)
        assert requests_since_border <= 1
        state = robot.state
        assert -1 <= state.action_index < max(len(state.plan), 1)


def test_with_settling_the_robot_stands_before_and_after_a_spot_turn() -> None:
    outputs = run(controller(settle_ticks=20), Corridor(), 12, {0: [Plan(1, (1, 0, 4))]})
    commands = [out.command for out in outputs]
    # it was moving (as far as it knows): one standing tick, then the turn from standstill
    assert outputs[0].operation == "change_orientation" and commands[0] == STOP
    turn = [i for i, c in enumerate(commands) if unlimited(c) == MotorCommand(90, 90, 0, 1)]
    assert turn == list(range(1, 7))  # six pulses per wheel, one a tick in the corridor
    # the last pulse came in the last tick: stand once more, then the exit
    assert outputs[7].operation == "change_orientation" and commands[7] == STOP
    assert outputs[8].operation == "exit_cell"


def test_settling_gives_up_after_its_tick_limit() -> None:
    class Coasting(Corridor):
        def drive(self, command: MotorCommand) -> None:
            super().drive(command)
            self.enc_left += 1  # a wheel that never stops turning

    outputs = run(controller(settle_ticks=3), Coasting(), 6, {0: [Plan(1, (1, 0, 4))]})
    assert [out.command for out in outputs[:3]] == [STOP] * 3
    assert outputs[3].command != STOP  # the turn starts after three ticks regardless


def test_settling_waits_for_several_quiet_ticks_when_asked() -> None:
    outputs = run(
        controller(settle_ticks=20, quiet_ticks=3), Corridor(), 16, {0: [Plan(1, (1, 0, 4))]}
    )
    commands = [out.command for out in outputs]
    assert commands[:3] == [STOP] * 3  # three ticks without a pulse before the turn
    turn = [i for i, c in enumerate(commands) if unlimited(c) == MotorCommand(90, 90, 0, 1)]
    assert turn == list(range(3, 9))
    assert commands[9:12] == [STOP] * 3 and outputs[12].operation == "exit_cell"


def crossing_frame(tick: int, y_uT: float, side: tuple[int, int]) -> SensorFrame:
    """A robot driving a pulse a wheel each tick: its reading at ``tick``."""
    return SensorFrame(
        t_s=tick * 0.05,
        td_us=(400, 400, side[0], side[1]),
        mag_uT=(0.0, y_uT, -45.0),
        enc_left=tick,
        enc_right=tick,
    )


@pytest.mark.parametrize(("border_at", "reset_total"), [("midpoint", 4), ("detection", 5)])
def test_the_entrance_counts_from_midway_between_a_yawed_robots_two_posts(
    border_at: str, reset_total: int
) -> None:
    localization = dataclasses.replace(paper_run_config().localization, border_at=border_at)
    tables = dataclasses.replace(paper_tables(), turn_settle_ticks=0)
    robot = OnboardController(controller_params(tables, localization, ROBOT))
    # The right post at tick 3, the left one at tick 5, both inside one dip.
    readings = {3: (-350.0, (300, 20)), 4: (-420.0, (300, 60)), 5: (-380.0, (10, 60))}
    outputs = []
    for tick in range(7):
        y_uT, side = readings.get(tick, (40.0, (300, 300)))
        inbox = [Plan(1, (0, 2, 4))] if tick == 0 else []
        outputs.append(robot.step(crossing_frame(tick, y_uT, side), inbox))
    assert [out.operation for out in outputs[4:7]] == ["exit_cell", "enter_cell", "enter_cell"]
    # The entrance into a turning cell stops at 2 x 15 pulses past the border's totals.
    assert outputs[5].command.stop_sum_at == 2 * reset_total + 2 * 15
    assert outputs[5].enc_left_since_reset == 5 - reset_total
