# Table of contents of the book (Jupyter Book 1, sphinx-external-toc "jb-book" format).
# Only the files listed here are built (only_build_toc_files: true in _config.yml).
# Chapters are numbered continuously across the numbered parts.
format: jb-book
root: book/intro
parts:
  - caption: Front matter
    chapters:
      - file: book/preface
      - file: book/notation

  - caption: The shaker rig
    numbered: true
    chapters:
      - file: notebooks/01_eccentric_axis_shaker
      - file: notebooks/02_actuator_mounting
      - file: notebooks/03_rig_components
      - file: notebooks/04_spectrum_and_tone
      - file: notebooks/05_carriage_servo
      - file: notebooks/06_servo_controller
      - file: notebooks/07_rig_evaluation
      - file: notebooks/08_linear_mount

  - caption: The platform
    numbered: true
    chapters:
      - file: notebooks/09_platform_axis_model
      - file: notebooks/10_friction
      - file: notebooks/11_natural_frequencies
      - file: notebooks/12_vibration_control
      - file: notebooks/13_friction_compensation_position
      - file: notebooks/14_experimental_tests

  # Part III, "When the model is wrong", goes here (caption: When the model is wrong;
  # numbered: true): the diagnosis, its statistics, bring your own data.

  - caption: Back matter
    chapters:
      - file: book/bibliography
