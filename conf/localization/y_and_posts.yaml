# This paper (section 6.3): y below the threshold while both side sensors see posts.
defaults:
  - /schema/localization/base@_here_
  - _self_

strategy: y_and_posts
min_pulses_between_borders: 8
