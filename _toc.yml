# Table of contents. File slugs are chosen once: renaming one breaks links.
format: jb-book
root: book/00_introduction
parts:
  - caption: The model and its first simulation
    numbered: false
    chapters:
      - file: book/01_free_body_diagram
      - file: book/02_state_space
      - file: book/03_euler_simulation
  - caption: Numerical methods and scale
    numbered: false
    chapters:
      - file: book/04_euler_accuracy
      - file: book/05_many_quadcopters
  - caption: Control
    numbered: false
    chapters:
      - file: book/06_hovering
      - file: book/07_feedback_pd
      - file: book/08_lqr
      - file: book/09_trajectory_tracking
      - file: book/10_real_world
      - file: book/11_sensors_delays
  - caption: Learning
    numbered: false
    chapters:
      - file: book/12_learning_to_hover
      - file: book/13_policy_gradients
      - file: book/14_racing
  - caption: Appendices
    numbered: false
    chapters:
      - file: book/appendix_benchmarks
      - file: book/appendix_reproducibility
      - file: book/appendix_libraries
      - file: book/references
      - file: book/glossary
      - file: book/instructor_guide
