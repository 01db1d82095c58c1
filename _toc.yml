# Table of contents. A file's name is its page's address and its number the chapter's: a chapter that
# moves keeps its old address as a redirect (book/_ext/moved_pages.py).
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
      - file: book/10_model_predictive_control
      - file: book/11_real_world
      - file: book/12_sensors_delays
  - caption: Learning
    numbered: false
    chapters:
      - file: book/13_learning_to_hover
      - file: book/14_policy_gradients
      - file: book/15_racing
  - caption: Towards a real vehicle
    numbered: false
    chapters:
      - file: book/16_reality_gap
  - caption: Appendices
    numbered: false
    chapters:
      - file: book/appendix_benchmarks
      - file: book/appendix_reproducibility
      - file: book/appendix_libraries
      - file: book/references
      - file: book/glossary
      - file: book/instructor_guide
