from mazebot_lab.app import main

main()
