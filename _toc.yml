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
