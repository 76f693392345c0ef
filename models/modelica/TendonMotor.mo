// The tendon-motor drive of the tendon-driven biped as flat Modelica: six motors M1..M3 of the
// legs l and r, each a brushed DC motor on a PWM driver, a gearhead with direction-dependent
// efficiency and an elasto-plastic stick, a spool and a series-elastic tendon that goes slack.
// Variables are named as tendon-cosim's tendon-motor unit names them (pwm_l1, tension_l1, ...);
// parameters as the keys of tendon-cosim's parameter file (motor.terminal_resistance ->
// motor_terminal_resistance), shared by the six motors. SI units; PWM counts 0..pwm_max_count.
// Plain Modelica 3: no library, no connectors, no events; the functions sit at the top level
// and call no other function.

function motorTorque "Motor torque after the motor's own friction: k_t i - k_t i_0 tanh(w_m/w_f) - b_v w_m (tanh from one exp)"
  input Real current(unit="A");
  input Real motorSpeed(unit="rad/s") "at the motor shaft";
  input Real torqueConstant(unit="N.m/A");
  input Real noLoadCurrent(unit="A");
  input Real viscousFriction(unit="N.m.s/rad");
  input Real frictionVelocity(unit="rad/s");
  output Real torque(unit="N.m");
protected
  Real x;
  Real t;
algorithm
  x := motorSpeed/frictionVelocity;
  t := exp(-2.0*abs(x));
  torque := torqueConstant*current - torqueConstant*noLoadCurrent*(sign(x)*((1.0 - t)/(1.0 + t))) - viscousFriction*motorSpeed;
end motorTorque;

function windingDrive "Voltage that drives the winding's current"
  input Real voltage(unit="V") "supply at the duty of the PWM";
  input Real fullVoltage(unit="V") "supply at full-scale PWM";
  input Real brake "1: the driver shorts the winding at PWM off, 0: it leaves it open";
  input Real emf(unit="V") "back-EMF";
  output Real drive(unit="V");
algorithm
  drive := brake*(voltage - emf) + (1.0 - brake)*(voltage/fullVoltage)*(fullVoltage - emf);
end windingDrive;

function gearGain "Output torque per N tau_m: eta_f driving, 1/eta_b back-driven, switched smoothly on the sign of the motor's power (tanh from one exp)"
  input Real motorTorque(unit="N.m");
  input Real motorSpeed(unit="rad/s");
  input Real efficiency;
  input Real efficiencyBack;
  input Real switchPower(unit="W");
  output Real gain;
protected
  Real back;
  Real x;
  Real t;
algorithm
  back := 1.0/efficiencyBack;
  x := motorTorque*motorSpeed/switchPower;
  t := exp(-2.0*abs(x));
  gain := 0.5*(efficiency + back) - 0.5*(back - efficiency)*(sign(x)*((1.0 - t)/(1.0 + t)));
end gearGain;

function tendonTension "Slack-able tendon: k s + c ds/dt while stretched, never pushes"
  input Real stretch(unit="m");
  input Real stretchRate(unit="m/s");
  input Real stiffness(unit="N/m");
  input Real damping(unit="N.s/m");
  output Real tension(unit="N");
algorithm
  tension := if stretch <= 0.0 then 0.0 else max(stiffness*stretch + damping*stretchRate, 0.0);
end tendonTension;

function stickTorque "Elasto-plastic Coulomb friction of the gearhead: a bristle from the anchor, clipped to the breakaway torque"
  input Real angle(unit="rad");
  input Real rate(unit="rad/s");
  input Real anchor(unit="rad");
  input Real limit(unit="N.m");
  input Real stiffness(unit="N.m/rad");
  input Real damping(unit="N.m.s/rad");
  output Real torque(unit="N.m");
algorithm
  torque := min(max(-stiffness*(angle - anchor) - damping*rate, -limit), limit);
end stickTorque;

function movedAnchor "The anchor at the start of a fixed integration sub-step: it stays while the bristle holds, it is dragged at the breakaway while sliding"
  input Real angle(unit="rad");
  input Real anchor(unit="rad");
  input Real limit(unit="N.m");
  input Real stiffness(unit="N.m/rad");
  output Real moved(unit="rad");
protected
  Real reach;
algorithm
  reach := limit/stiffness;
  moved := if stiffness <= 0.0 then angle else (if angle - anchor > reach then angle - reach else (if angle - anchor < -reach then angle + reach else anchor));
end movedAnchor;

function anchorRate "The anchor's continuous-time rate: still while the bristle holds, with the spool while it slides"
  input Real angle(unit="rad");
  input Real rate(unit="rad/s");
  input Real anchor(unit="rad");
  input Real limit(unit="N.m");
  input Real stiffness(unit="N.m/rad");
  output Real anchorSpeed(unit="rad/s");
algorithm
  anchorSpeed := if stiffness <= 0.0 then rate else (if (angle - anchor >= limit/stiffness and rate > 0.0) or (angle - anchor <= -limit/stiffness and rate < 0.0) then rate else 0.0);
end anchorRate;

model TendonMotor "Six tendon motors (DC motor on a PWM driver, gearhead with stick, spool, slack-able series-elastic tendon) of the tendon-driven biped, M1..M3 of legs l and r"
  parameter Real pwm_max_count(unit="1") = 255.0 "PWM full scale (counts)";
  parameter Real pwm_max_voltage(unit="V") = 8.5 "terminal voltage at full-scale PWM";
  parameter Real pwm_brake(unit="1") = 1.0 "driver at PWM off: 1 brake (winding shorted), 0 coast (open); pwm.decay_mode";
  parameter Real motor_terminal_resistance(unit="Ohm") = 10.0 "winding resistance";
  parameter Real motor_torque_constant(unit="N.m/A") = 0.0245 "torque constant (= back-EMF constant, V.s/rad)";
  parameter Real motor_rotor_inertia(unit="kg.m2") = 8.0e-8 "rotor inertia at the motor shaft";
  parameter Real motor_no_load_current(unit="A") = 0.02 "no-load current (the motor's Coulomb friction)";
  parameter Real motor_viscous_friction(unit="N.m.s/rad") = 1.0e-7 "viscous friction at the motor shaft";
  parameter Real motor_friction_velocity(unit="rad/s") = 10.0 "regularisation speed of the no-load friction, tanh(w/w_f)";
  parameter Real gearhead_ratio(unit="1") = 21.0 "gear reduction N";
  parameter Real gearhead_efficiency(unit="1") = 0.797148 "driving efficiency: output torque eta_f N tau_m";
  parameter Real gearhead_efficiency_back(unit="1") = 0.644333 "back-driven efficiency: the load overcomes N tau_m / eta_b";
  parameter Real gearhead_efficiency_switch_power(unit="W") = 1.0 "motor power over which the gain switches, tanh(P/P_s)";
  parameter Real gearhead_coulomb_torque(unit="N.m") = 0.0150943 "breakaway torque of the gearhead's stick at its output (0: no stick)";
  parameter Real gearhead_stick_stiffness(unit="N.m/rad") = 50.0 "bristle stiffness of the stick";
  parameter Real gearhead_stick_damping(unit="N.m.s/rad") = 0.025 "bristle damping of the stick";
  parameter Real routing_spool_radius(unit="m") = 0.008 "spool radius";
  parameter Real tendon_stiffness(unit="N/m") = 20000.0 "tendon stiffness";
  parameter Real tendon_damping(unit="N.s/m") = 20.0 "tendon damping";
  parameter Real tendon_slack(unit="m") = 0.0 "tendon slack: stretch = r_s theta - excursion - slack";
  parameter Real max_substep(unit="s") = 0.5*min(gearhead_ratio^2*motor_rotor_inertia/(1.0/gearhead_efficiency_back*gearhead_ratio^2*(motor_viscous_friction + motor_torque_constant*motor_no_load_current/motor_friction_velocity) + 1.0/gearhead_efficiency_back*gearhead_ratio^2*motor_torque_constant^2/motor_terminal_resistance + (gearhead_ratio*(motor_torque_constant*pwm_max_voltage/motor_terminal_resistance))^2*0.5*(1.0/gearhead_efficiency_back - gearhead_efficiency)/gearhead_efficiency_switch_power + tendon_damping*routing_spool_radius^2 + (if gearhead_coulomb_torque > 0.0 then gearhead_stick_damping else 0.0)), sqrt(gearhead_ratio^2*motor_rotor_inertia/max(tendon_stiffness*routing_spool_radius^2 + (if gearhead_coulomb_torque > 0.0 then gearhead_stick_stiffness else 0.0), 1e-300))) "half the fastest time constant: a stable fixed RK4 sub-step";
  input Real pwm_l1(unit="1") "PWM of motor l1, 0..pwm_max_count (clipped)";
  input Real excursion_l1(unit="m") "tendon path excursion of motor l1";
  input Real excursion_rate_l1(unit="m/s") "excursion rate of motor l1";
  input Real pwm_l2(unit="1") "PWM of motor l2, 0..pwm_max_count (clipped)";
  input Real excursion_l2(unit="m") "tendon path excursion of motor l2";
  input Real excursion_rate_l2(unit="m/s") "excursion rate of motor l2";
  input Real pwm_l3(unit="1") "PWM of motor l3, 0..pwm_max_count (clipped)";
  input Real excursion_l3(unit="m") "tendon path excursion of motor l3";
  input Real excursion_rate_l3(unit="m/s") "excursion rate of motor l3";
  input Real pwm_r1(unit="1") "PWM of motor r1, 0..pwm_max_count (clipped)";
  input Real excursion_r1(unit="m") "tendon path excursion of motor r1";
  input Real excursion_rate_r1(unit="m/s") "excursion rate of motor r1";
  input Real pwm_r2(unit="1") "PWM of motor r2, 0..pwm_max_count (clipped)";
  input Real excursion_r2(unit="m") "tendon path excursion of motor r2";
  input Real excursion_rate_r2(unit="m/s") "excursion rate of motor r2";
  input Real pwm_r3(unit="1") "PWM of motor r3, 0..pwm_max_count (clipped)";
  input Real excursion_r3(unit="m") "tendon path excursion of motor r3";
  input Real excursion_rate_r3(unit="m/s") "excursion rate of motor r3";
  output Real tension_l1(unit="N") "tendon tension of motor l1";
  output Real current_l1(unit="A") "motor current of motor l1";
  output Real motor_speed_l1(unit="rad/s") "speed of motor l1 at the gearhead output";
  output Real tension_l2(unit="N") "tendon tension of motor l2";
  output Real current_l2(unit="A") "motor current of motor l2";
  output Real motor_speed_l2(unit="rad/s") "speed of motor l2 at the gearhead output";
  output Real tension_l3(unit="N") "tendon tension of motor l3";
  output Real current_l3(unit="A") "motor current of motor l3";
  output Real motor_speed_l3(unit="rad/s") "speed of motor l3 at the gearhead output";
  output Real tension_r1(unit="N") "tendon tension of motor r1";
  output Real current_r1(unit="A") "motor current of motor r1";
  output Real motor_speed_r1(unit="rad/s") "speed of motor r1 at the gearhead output";
  output Real tension_r2(unit="N") "tendon tension of motor r2";
  output Real current_r2(unit="A") "motor current of motor r2";
  output Real motor_speed_r2(unit="rad/s") "speed of motor r2 at the gearhead output";
  output Real tension_r3(unit="N") "tendon tension of motor r3";
  output Real current_r3(unit="A") "motor current of motor r3";
  output Real motor_speed_r3(unit="rad/s") "speed of motor r3 at the gearhead output";
  Real theta_l1(unit="rad", start=0.0) "spool angle of motor l1 at the gearhead output";
  Real omega_l1(unit="rad/s", start=0.0) "gearhead output speed of motor l1";
  Real anchor_l1(unit="rad", start=0.0) "anchor of the gearhead stick of motor l1";
  Real anchor_moved_l1(unit="rad") "anchor of motor l1 at the start of a fixed sub-step";
  Real motor_torque_l1(unit="N.m") "torque of motor l1 at the motor shaft, after its friction";
  Real theta_l2(unit="rad", start=0.0) "spool angle of motor l2 at the gearhead output";
  Real omega_l2(unit="rad/s", start=0.0) "gearhead output speed of motor l2";
  Real anchor_l2(unit="rad", start=0.0) "anchor of the gearhead stick of motor l2";
  Real anchor_moved_l2(unit="rad") "anchor of motor l2 at the start of a fixed sub-step";
  Real motor_torque_l2(unit="N.m") "torque of motor l2 at the motor shaft, after its friction";
  Real theta_l3(unit="rad", start=0.0) "spool angle of motor l3 at the gearhead output";
  Real omega_l3(unit="rad/s", start=0.0) "gearhead output speed of motor l3";
  Real anchor_l3(unit="rad", start=0.0) "anchor of the gearhead stick of motor l3";
  Real anchor_moved_l3(unit="rad") "anchor of motor l3 at the start of a fixed sub-step";
  Real motor_torque_l3(unit="N.m") "torque of motor l3 at the motor shaft, after its friction";
  Real theta_r1(unit="rad", start=0.0) "spool angle of motor r1 at the gearhead output";
  Real omega_r1(unit="rad/s", start=0.0) "gearhead output speed of motor r1";
  Real anchor_r1(unit="rad", start=0.0) "anchor of the gearhead stick of motor r1";
  Real anchor_moved_r1(unit="rad") "anchor of motor r1 at the start of a fixed sub-step";
  Real motor_torque_r1(unit="N.m") "torque of motor r1 at the motor shaft, after its friction";
  Real theta_r2(unit="rad", start=0.0) "spool angle of motor r2 at the gearhead output";
  Real omega_r2(unit="rad/s", start=0.0) "gearhead output speed of motor r2";
  Real anchor_r2(unit="rad", start=0.0) "anchor of the gearhead stick of motor r2";
  Real anchor_moved_r2(unit="rad") "anchor of motor r2 at the start of a fixed sub-step";
  Real motor_torque_r2(unit="N.m") "torque of motor r2 at the motor shaft, after its friction";
  Real theta_r3(unit="rad", start=0.0) "spool angle of motor r3 at the gearhead output";
  Real omega_r3(unit="rad/s", start=0.0) "gearhead output speed of motor r3";
  Real anchor_r3(unit="rad", start=0.0) "anchor of the gearhead stick of motor r3";
  Real anchor_moved_r3(unit="rad") "anchor of motor r3 at the start of a fixed sub-step";
  Real motor_torque_r3(unit="N.m") "torque of motor r3 at the motor shaft, after its friction";
initial equation
  // each tendon just taut at the first excursion, the stick unstressed
  theta_l1 = (excursion_l1 + tendon_slack)/routing_spool_radius;
  anchor_l1 = theta_l1;
  theta_l2 = (excursion_l2 + tendon_slack)/routing_spool_radius;
  anchor_l2 = theta_l2;
  theta_l3 = (excursion_l3 + tendon_slack)/routing_spool_radius;
  anchor_l3 = theta_l3;
  theta_r1 = (excursion_r1 + tendon_slack)/routing_spool_radius;
  anchor_r1 = theta_r1;
  theta_r2 = (excursion_r2 + tendon_slack)/routing_spool_radius;
  anchor_r2 = theta_r2;
  theta_r3 = (excursion_r3 + tendon_slack)/routing_spool_radius;
  anchor_r3 = theta_r3;
equation
  current_l1 = windingDrive(pwm_max_voltage*min(max(pwm_l1, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_l1))/motor_terminal_resistance;
  tension_l1 = tendonTension(routing_spool_radius*theta_l1 - excursion_l1 - tendon_slack, routing_spool_radius*omega_l1 - excursion_rate_l1, tendon_stiffness, tendon_damping);
  der(theta_l1) = omega_l1;
  motor_torque_l1 = motorTorque(current_l1, gearhead_ratio*omega_l1, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_l1) = (gearGain(motor_torque_l1, gearhead_ratio*omega_l1, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_l1 + stickTorque(theta_l1, omega_l1, anchor_l1, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_l1)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_l1) = anchorRate(theta_l1, omega_l1, anchor_l1, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_l1 = movedAnchor(theta_l1, anchor_l1, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_l1 = omega_l1;

  current_l2 = windingDrive(pwm_max_voltage*min(max(pwm_l2, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_l2))/motor_terminal_resistance;
  tension_l2 = tendonTension(routing_spool_radius*theta_l2 - excursion_l2 - tendon_slack, routing_spool_radius*omega_l2 - excursion_rate_l2, tendon_stiffness, tendon_damping);
  der(theta_l2) = omega_l2;
  motor_torque_l2 = motorTorque(current_l2, gearhead_ratio*omega_l2, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_l2) = (gearGain(motor_torque_l2, gearhead_ratio*omega_l2, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_l2 + stickTorque(theta_l2, omega_l2, anchor_l2, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_l2)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_l2) = anchorRate(theta_l2, omega_l2, anchor_l2, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_l2 = movedAnchor(theta_l2, anchor_l2, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_l2 = omega_l2;

  current_l3 = windingDrive(pwm_max_voltage*min(max(pwm_l3, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_l3))/motor_terminal_resistance;
  tension_l3 = tendonTension(routing_spool_radius*theta_l3 - excursion_l3 - tendon_slack, routing_spool_radius*omega_l3 - excursion_rate_l3, tendon_stiffness, tendon_damping);
  der(theta_l3) = omega_l3;
  motor_torque_l3 = motorTorque(current_l3, gearhead_ratio*omega_l3, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_l3) = (gearGain(motor_torque_l3, gearhead_ratio*omega_l3, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_l3 + stickTorque(theta_l3, omega_l3, anchor_l3, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_l3)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_l3) = anchorRate(theta_l3, omega_l3, anchor_l3, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_l3 = movedAnchor(theta_l3, anchor_l3, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_l3 = omega_l3;

  current_r1 = windingDrive(pwm_max_voltage*min(max(pwm_r1, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_r1))/motor_terminal_resistance;
  tension_r1 = tendonTension(routing_spool_radius*theta_r1 - excursion_r1 - tendon_slack, routing_spool_radius*omega_r1 - excursion_rate_r1, tendon_stiffness, tendon_damping);
  der(theta_r1) = omega_r1;
  motor_torque_r1 = motorTorque(current_r1, gearhead_ratio*omega_r1, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_r1) = (gearGain(motor_torque_r1, gearhead_ratio*omega_r1, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_r1 + stickTorque(theta_r1, omega_r1, anchor_r1, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_r1)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_r1) = anchorRate(theta_r1, omega_r1, anchor_r1, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_r1 = movedAnchor(theta_r1, anchor_r1, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_r1 = omega_r1;

  current_r2 = windingDrive(pwm_max_voltage*min(max(pwm_r2, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_r2))/motor_terminal_resistance;
  tension_r2 = tendonTension(routing_spool_radius*theta_r2 - excursion_r2 - tendon_slack, routing_spool_radius*omega_r2 - excursion_rate_r2, tendon_stiffness, tendon_damping);
  der(theta_r2) = omega_r2;
  motor_torque_r2 = motorTorque(current_r2, gearhead_ratio*omega_r2, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_r2) = (gearGain(motor_torque_r2, gearhead_ratio*omega_r2, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_r2 + stickTorque(theta_r2, omega_r2, anchor_r2, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_r2)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_r2) = anchorRate(theta_r2, omega_r2, anchor_r2, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_r2 = movedAnchor(theta_r2, anchor_r2, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_r2 = omega_r2;

  current_r3 = windingDrive(pwm_max_voltage*min(max(pwm_r3, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_r3))/motor_terminal_resistance;
  tension_r3 = tendonTension(routing_spool_radius*theta_r3 - excursion_r3 - tendon_slack, routing_spool_radius*omega_r3 - excursion_rate_r3, tendon_stiffness, tendon_damping);
  der(theta_r3) = omega_r3;
  motor_torque_r3 = motorTorque(current_r3, gearhead_ratio*omega_r3, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_r3) = (gearGain(motor_torque_r3, gearhead_ratio*omega_r3, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_r3 + stickTorque(theta_r3, omega_r3, anchor_r3, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_r3)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_r3) = anchorRate(theta_r3, omega_r3, anchor_r3, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_r3 = movedAnchor(theta_r3, anchor_r3, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_r3 = omega_r3;
  annotation(__tendon_cosim(
    input_rates(excursion_l1 = "excursion_rate_l1", excursion_l2 = "excursion_rate_l2", excursion_l3 = "excursion_rate_l3", excursion_r1 = "excursion_rate_r1", excursion_r2 = "excursion_rate_r2", excursion_r3 = "excursion_rate_r3"),
    substep_update(anchor_l1 = "anchor_moved_l1", anchor_l2 = "anchor_moved_l2", anchor_l3 = "anchor_moved_l3", anchor_r1 = "anchor_moved_r1", anchor_r2 = "anchor_moved_r2", anchor_r3 = "anchor_moved_r3"),
    max_substep = max_substep));
end TendonMotor;
