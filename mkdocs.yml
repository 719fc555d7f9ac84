# The documentation site: the guides in docs/ and the API reference generated from the
# docstrings (mkdocstrings). Build: .venv/bin/mkdocs build --strict (tests/python/test_docs.py).
site_name: wbid
site_description: Whole-body inverse dynamics for legged robots
docs_dir: docs
site_dir: site
strict: true
nav:
  - Home: index.md
  - Tutorial:
      - tutorial/index.md
      - 1. Joint-space inverse dynamics: tutorial/01_joint_space.md
      - 2. Task-space inverse dynamics: tutorial/02_task_space.md
      - 3. Feasibility constraints: tutorial/03_limits.md
      - 4. The floating base: tutorial/04_floating_base.md
      - 5. Contacts: tutorial/05_contacts.md
      - 6. Force and acceleration tasks: tutorial/06_force_vs_acceleration.md
      - 7. The reduced problem: tutorial/07_reduced.md
      - 8. Soft ground: tutorial/08_soft_ground.md
      - 9. The HyQ crawl: tutorial/09_crawl.md
      - 10. A lab: tutorial/10_lab.md
  - Guides:
      - Robot configs: robot_configs.md
      - Strict priorities: hierarchy.md
      - Humanoids and arms: humanoids.md
      - Dynamic gaits (trot + MPC): trot.md
      - Robust locomotion: robustness.md
      - State estimation: estimation.md
      - Fault campaigns: campaign.md
      - ROS 2 nodes: ros2.md
      - Soft terrain: soft_terrain.md
  - API reference:
      - Robot and state: api/robot.md
      - Controller: api/controller.md
      - Tasks: api/tasks.md
      - Contacts and constraints: api/contacts.md
      - QP solvers and the hierarchy: api/solvers.md
      - Planning (MPC, gaits): api/mpc.md
      - Locomotion loop and ROS 2: api/ros.md
      - Tasks written in Python: api/extending.md
plugins:
  - mkdocstrings:
      handlers:
        python:
          options:
            show_root_heading: true
            show_source: false
            members_order: source
            docstring_style: google
            show_signature_annotations: true
            separate_signature: true
validation:
  links:
    not_found: warn
