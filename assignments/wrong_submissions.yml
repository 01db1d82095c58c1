# Deliberate mistakes, one submission per problem set, that the grading test
# (tests/test_assignments.py) applies to the reference solution. Each mistake is one typical
# error: the question it breaks must lose marks (but not all of them, where the question has
# partial credit) and the grader's output must say what is wrong (`message`, a piece of the
# failing test's message). Questions without a mistake keep full marks.
ps1_model_euler:
  - question: q2
    find: "phi_ddot = p.l * u2 / p.I"
    replace: "phi_ddot = u2 / p.I"
    message: "the torque of u2 is l u2"
  - question: q3
    find: "x[k + 1] = x[k] + (t[k + 1] - t[k]) * dynamics(x[k], u, params)"
    replace: "x[k + 1] = x[k] + (t[1] - t[0]) * dynamics(x[k], u, params)"
    message: "use each step's own length"
  - question: q4
    find: "predicted_error = -0.5 * z_ddot * (t[1] - t[0]) * t[-1]"
    replace: "predicted_error = 0.5 * z_ddot * (t[1] - t[0]) * t[-1]"
    message: "a negative error"
ps2_numerics_scale:
  - question: q2
    find: "predicted_rk4 = 4"
    replace: "predicted_rk4 = 2"
    message: "fourth order"
  - question: q3
    find: "dt_max_euler = 2 / abs(lam)"
    replace: "dt_max_euler = 1 / abs(lam)"
    message: "dt <= 2 / |lambda|"
  - question: q4
    find: "U = np.column_stack([p.m * p.g * (1 + eps), np.zeros(1000)])"
    replace: "U = np.column_stack([p.m * p.g * (1 + eps.mean()) * np.ones(1000), np.zeros(1000)])"
    message: "give every vehicle its own u1"
ps3_control:
  - question: q1
    find: "A[3, 2] = -p.g"
    replace: "A[3, 2] = p.g"
    message: "-g phi"
  - question: q3
    find: "zeta, omega_n = 1.0, 3.0"
    replace: "zeta, omega_n = 0.6, 3.0"
    message: "raise the damping ratio"
  - question: q4
    find: "K = np.linalg.solve(R, B.T @ P)"
    replace: "K = B.T @ P"
    message: "K = R^-1 B^T P"
ps4_learning:
  - question: q2
    find: "G += r * alive"
    replace: "G += r"
    message: "mask its later rewards"
  - question: q3
    find: "W = W + alpha"
    replace: "W = W - alpha"
    message: "step up the returns"
  - question: q4
    find: "centre = (k + z**2 / 2) / (n + z**2)\n    half = z / (n + z**2) * np.sqrt(k * (n - k) / n + z**2 / 4)"
    replace: "centre = k / n\n    half = z * np.sqrt(centre * (1 - centre) / n)"
    message: "not the Wilson score interval"
  - question: q5
    find: "self._phi = self.potential(obs)  # the potential of the episode's first state"
    replace: "pass  # the potential is set once, in __init__"
    message: "reset must store its potential"
capstone_gate_course:
  - question: course
    find: "GATES[gate, 1], 0.0, 1.2, 0.0, 0.0]"
    replace: "GATES[gate, 1], 0.0, 0.5, 0.0, 0.0]"
    message: "within 6 s"
ps5_mpc:
  - question: q1
    find: "E = scipy.linalg.expm(M * dt)\nA_d, B_d = E[:6, :6], E[:6, 6:]"
    replace: "A_d, B_d = np.eye(6) + A * dt, B * dt"
    message: "exact zero-order hold"
  - question: q3
    find: "Q_bar = scipy.linalg.block_diag(*([Q_d] * (N - 1) + [P_d]))"
    replace: "Q_bar = scipy.linalg.block_diag(*([Q_d] * N))"
    message: "terminal cost"
  - question: q4
    find: "lqr_peak = float(np.max(thrusts_from_inputs(u_lqr)))"
    replace: "lqr_peak = float(u_lqr[0] / 2)"
    message: "F1 = (u1 + u2) / 2"
ps6_reality:
  - question: q1
    find: "tau_hat = float(-1.0 / slope)"
    replace: "tau_hat = float(1.0 / slope)"
    message: "the slope of log(1 - F/F_cmd) is -1/tau"
  - question: q2
    find: "se = np.sqrt(np.diag(cov))"
    replace: "se = np.diag(cov)"
    message: "square roots of the diagonal"
  - question: q3
    find: "D[0, 0] = 0.0  # the constant is not penalised"
    replace: "D[0, 0] = 1.0  # the constant is penalised like the others"
    message: "neither standardised nor penalised"
capstone_real_vehicle:
  - question: q1
    find: "thrust_scale = fit.estimates[\"F_max\"] / NOMINAL.F_max"
    replace: "thrust_scale = fit.estimates[\"F_max\"]"
    message: "the identified F_max / the nominal F_max"
  - question: course
    find: "tau = model.params.lag + model.delay"
    replace: "tau = 0.005  # the rotors taken as nearly instant"
    message: "the vehicle touched the ground"
  - question: q3
    find: "(1.0 - 1.0 / kappa)"
    replace: "(1.0 / kappa - 1.0)"
    message: "kappa (m g - k_z e_z) = m g"
